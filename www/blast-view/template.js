// The shadow tree every <blast-view> holds: its canvas and the parts a page can style (canvas,
// controls, pace, drop-hint, notice, progress, cancel, error), with the element's own style.

const STYLE = `
:host { display: block; position: relative; width: 100%; height: 300px; contain: content; }
canvas { display: block; width: 100%; height: 100%; touch-action: none; outline: none; }
.bar { position: absolute; left: 8px; bottom: 8px; display: flex; gap: 6px; align-items: center; }
.pace { font: 11px system-ui, sans-serif; color: #ddd; text-shadow: 0 0 2px #000; }
.bar[hidden], .err[hidden], .drop[hidden], .notice[hidden], .progress[hidden] { display: none; }
.progress { position: absolute; left: 50%; bottom: 44px; transform: translateX(-50%); display: flex; gap: 8px; align-items: center; padding: 6px 10px; font: 12px system-ui, sans-serif; color: #eee; background: #20242bdd; border: 1px solid #777; border-radius: 4px; }
.progress progress { width: 120px; }
button { font: 12px system-ui, sans-serif; padding: 3px 9px; border-radius: 4px; border: 1px solid #888; background: #2b2f36cc; color: #eee; cursor: pointer; }
.err { position: absolute; inset: auto 8px 8px 8px; padding: 6px 8px; font: 12px system-ui, sans-serif; color: #fff; background: #6b1f24e6; border-radius: 4px; white-space: pre-wrap; }
.notice { position: absolute; left: 50%; top: 12px; transform: translateX(-50%); max-width: calc(100% - 24px); padding: 6px 10px; font: 12px system-ui, sans-serif; color: #eee; background: #20242bdd; border: 1px solid #777; border-radius: 4px; }
.drop { position: absolute; inset: 0; display: grid; place-items: center; background: #0009; color: #eee; font: 16px system-ui, sans-serif; pointer-events: none; }
`;

export const SHADOW_HTML = `<style>${STYLE}</style><canvas part="canvas"></canvas>
      <div class="bar" part="controls" hidden><button data-act="detonate">Detonate</button><button data-act="reset">Reset</button><span class="pace" part="pace"></span></div>
      <div class="drop" part="drop-hint" hidden>Drop a .glb, or a .gltf with its .bin and images</div>
      <div class="notice" part="notice" role="status" hidden></div>
      <div class="progress" part="progress" hidden><progress max="100" value="0"></progress><span class="ptext" role="status"></span><button data-act="cancel" part="cancel">Cancel</button></div>
      <div class="err" part="error" role="alert" hidden></div>`;
