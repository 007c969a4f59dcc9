// docs/widget.md, the widget's reference, against what it describes (no browser): every
// attribute, property, method, static member and event that www/blast-view.d.ts declares has a
// row in the page's table for its kind, and every row names something declared; the
// Attributes table has one row per row of the attribute table (www/blast-view/attributes.js),
// with the same property, type and default, and names no attribute that table lacks.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { ATTRIBUTES } from '../../www/blast-view/attributes.js';

const dts = await readFile('www/blast-view.d.ts', 'utf8');
const docs = await readFile('docs/widget.md', 'utf8');

/** The declarations of BlastViewElement: {statics, properties, methods} (names). */
function declarations() {
  const start = dts.indexOf('export declare class BlastViewElement extends HTMLElement {');
  assert.ok(start >= 0, 'blast-view.d.ts declares no BlastViewElement class');
  const body = dts.slice(dts.indexOf('{', start) + 1, dts.indexOf('\ndeclare global'))
    .replace(/\/\*[\s\S]*?\*\//g, '').replace(/\/\/.*$/gm, '');
  const out = { statics: new Set(), properties: new Set(), methods: new Set() };
  for (const [, isStatic, accessor, name, after] of body.matchAll(/^\s*(static\s+)?(?:readonly\s+)?([gs]et\s+)?([A-Za-z_$][\w$]*)\??\s*([(:<])/gm)) {
    if (name === 'addEventListener' || name === 'removeEventListener') continue; // the DOM's, typed for the events
    if (isStatic) out.statics.add(name);
    else if (after === ':' || accessor) out.properties.add(name);
    else out.methods.add(name);
  }
  return out;
}

/** The attributes the declarations name: each reflecting property's comment starts with it. */
function declaredAttributes() {
  const section = dts.slice(dts.indexOf('Properties reflecting attributes'), dts.indexOf('Read-only state'));
  return [...section.matchAll(/\/\*\*\s*`([a-z][a-z-]*)`/g)].map((m) => m[1]);
}

const declaredEvents = () => {
  const map = dts.slice(dts.indexOf('interface BlastViewEventMap'), dts.indexOf('export declare class'));
  return [...map.matchAll(/^\s*'?([\w-]+)'?: CustomEvent</gm)].map((m) => m[1]);
};

/** The rows of the first table under heading `## title` of docs/widget.md, as cell arrays. */
function rows(title) {
  const at = docs.indexOf(`\n## ${title}\n`);
  assert.ok(at >= 0, `docs/widget.md has no "## ${title}" section`);
  const section = docs.slice(at + 1).split(/\n## /)[0];
  const lines = section.split('\n').filter((l) => l.startsWith('|'));
  assert.ok(lines.length > 2, `"## ${title}" has no table`);
  return lines.slice(2).map((l) => l.slice(1, -1).split(' | ').map((c) => c.trim()));
}

/** `name`, `name(…)` or `BlastViewElement.name…` in a table's first cell → name. */
const named = (cell) => /^`(?:BlastViewElement\.)?([\w-]+)/.exec(cell)?.[1];

test('docs/widget.md documents every attribute, with the attribute table\'s property, type and default', () => {
  const documented = new Map(rows('Attributes').map((c) => [named(c[0]), c]));
  for (const row of ATTRIBUTES) {
    const cells = documented.get(row.attribute);
    assert.ok(cells, `docs/widget.md's Attributes table lacks ${row.attribute}`);
    assert.equal(cells[1], `\`${row.property}\``, `${row.attribute}: its property`);
    assert.equal(cells[2], row.type, `${row.attribute}: its type`);
    const fallback = row.default === null || row.default === false ? '—' : `\`${row.default}\``;
    assert.equal(cells[3], fallback, `${row.attribute}: the docs' default, the attribute table's ${row.default}`);
  }
  const table = new Set(ATTRIBUTES.map((r) => r.attribute));
  for (const name of documented.keys()) assert.ok(table.has(name), `docs/widget.md documents an attribute "${name}" the attribute table does not have`);
  for (const name of declaredAttributes()) {
    assert.ok(table.has(name), `blast-view.d.ts names an attribute "${name}" the attribute table does not have`);
    assert.ok(documented.has(name), `docs/widget.md does not document the attribute ${name}`);
  }
  assert.ok(declaredAttributes().length >= ATTRIBUTES.length - 1, `blast-view.d.ts names ${declaredAttributes().length} attributes`);
});

test('docs/widget.md documents every property, method, static member and event blast-view.d.ts declares, and no other', () => {
  const { statics, properties, methods } = declarations();
  assert.ok(properties.size >= 25 && methods.size >= 11 && statics.size >= 7, `${properties.size} properties, ${methods.size} methods, ${statics.size} statics: the declarations were not read`);
  const reflecting = new Set(rows('Attributes').map((c) => named(c[1])));
  const sections = {
    Properties: [new Set([...properties].filter((p) => !reflecting.has(p))), 'property'],
    Methods: [methods, 'method'],
    'Static members': [statics, 'static member'],
    Events: [new Set(declaredEvents()), 'event'],
  };
  assert.ok(sections.Events[0].size >= 13, [...sections.Events[0]].join(' '));
  for (const [title, [declared, kind]] of Object.entries(sections)) {
    const documented = new Set(rows(title).map((c) => named(c[0])));
    for (const name of declared) assert.ok(documented.has(name), `docs/widget.md's ${title} table does not document the ${kind} ${name}`);
    for (const name of documented) assert.ok(declared.has(name), `docs/widget.md's ${title} table documents a ${kind} "${name}" that blast-view.d.ts does not declare`);
  }
  for (const p of properties) assert.ok(reflecting.has(p) || sections.Properties[0].has(p));
  for (const m of ['detonate', 'load', 'bake', 'speedProfile']) assert.ok(methods.has(m), `blast-view.d.ts declares no ${m}()`);
});
