// Files dropped on a <blast-view> with the drop-files attribute are loaded as by load(); while
// they are dragged over it, the element shows its hint (part "drop-hint").

export const DropMixin = (Base) => class extends Base {
  constructor() {
    super();
    const inside = (node) => node && (node === this || this.contains(node));
    this.addEventListener('dragover', (e) => {
      if (!this.hasAttribute('drop-files')) return;
      e.preventDefault();
      this._drop.hidden = false;
    });
    this.addEventListener('dragleave', (e) => { if (!inside(e.relatedTarget)) this._drop.hidden = true; });
    this.addEventListener('drop', (e) => {
      this._drop.hidden = true;
      if (!this.hasAttribute('drop-files')) return;
      e.preventDefault();
      this.load(e.dataTransfer?.files ?? []).catch(() => {}); // reported through the error event
    });
  }
};
