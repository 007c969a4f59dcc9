// The attributes of <blast-view>: one row each, with the property it reflects to, its type and
// its default. This table is the widget's one source of defaults: the element's properties,
// `observedAttributes` and every feature that reads an attribute take them from here, before
// any wasm is loaded. The defaults that the Rust side also has (the cut's pieces and seed, the
// mode and the units) are checked against it by tests/e2e/attributes.test.mjs, and
// docs/widget.md is checked against this table and blast-view.d.ts by tests/e2e/docs.test.mjs.
// It needs no DOM, so that Node can import it.
//
// Types: 'string' (the attribute's text, or the default when absent), 'number' (the text as a
// number), 'boolean' (present or not; the default is always false), 'params' ("name=value;
// …": its property is the element's own, see settings.js).

const row = (property, attribute, type, fallback) => Object.freeze({ property, attribute, type, default: fallback });

export const ATTRIBUTES = Object.freeze([
  row('src', 'src', 'string', null),
  row('pieces', 'pieces', 'number', 86),
  row('seed', 'seed', 'number', 1),
  row('parts', 'parts', 'boolean', false),
  row('blast', 'blast', 'string', null),
  row('params', 'params', 'params', null),
  row('mode', 'mode', 'string', 'relative'),
  row('units', 'units', 'string', 'm'),
  row('timeScale', 'time-scale', 'string', 'model'),
  row('speed', 'speed', 'number', 1),
  row('follow', 'follow', 'string', 'blast'),
  row('show', 'show', 'string', 'cracks ground flash smoke'),
  row('backend', 'backend', 'string', 'auto'),
  row('solver', 'solver', 'string', 'auto'),
  row('alt', 'alt', 'string', null),
  row('autoplay', 'autoplay', 'boolean', false),
  row('controls', 'controls', 'boolean', false),
  row('placeOnClick', 'place-on-click', 'boolean', false),
  row('dropFiles', 'drop-files', 'boolean', false),
]);

/** The overlays the `show` attribute lists, space-separated. */
export const OVERLAYS = Object.freeze(['cracks', 'front', 'slice', 'arrows', 'ground', 'flash', 'smoke']);

/** Every attribute's name: the element's `observedAttributes`. */
export const ATTRIBUTE_NAMES = Object.freeze(ATTRIBUTES.map((r) => r.attribute));

const byAttribute = new Map(ATTRIBUTES.map((r) => [r.attribute, r]));

/** The default of attribute `name` (its value when absent). */
export function defaultOf(name) {
  const r = byAttribute.get(name);
  if (!r) throw new Error(`<blast-view> has no attribute "${name}"`);
  return r.default;
}
