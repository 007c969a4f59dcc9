// The widget's attribute table (www/blast-view/attributes.js, the one source of its defaults)
// against the Rust side, in headless Chromium: the defaults the widget asks for when an
// attribute is absent must be the ones the wasm module itself starts with. A view made
// directly on the bindings (no widget) is cut with Rust's own defaults (FractureParams'
// pieces and seed, whole model), in Rust's default mode and unit, playing at the model's pace;
// the table must say the same. Every numeric attribute whose name is a row of
// parameter_table() must also have that row's default.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { useBrowser, openPage } from './browser.mjs';

const browser = useBrowser('www', { built: 'www/pkg/blastfield_bg.wasm' });

test('the attribute table: one row per attribute and property, observedAttributes from it', async () => {
  const { ATTRIBUTES, ATTRIBUTE_NAMES, defaultOf } = await import('../../www/blast-view/attributes.js');
  const camel = (a) => a.replace(/-([a-z])/g, (_, c) => c.toUpperCase());
  assert.equal(new Set(ATTRIBUTES.map((r) => r.attribute)).size, ATTRIBUTES.length, 'an attribute is listed twice');
  for (const r of ATTRIBUTES) {
    assert.equal(r.property, camel(r.attribute), `${r.attribute} reflects to ${r.property}`);
    assert.ok(['string', 'number', 'boolean', 'params'].includes(r.type), `${r.attribute}: type ${r.type}`);
    if (r.type === 'boolean') assert.equal(r.default, false, `${r.attribute}: a boolean attribute is false when absent`);
    if (r.type === 'number') assert.equal(typeof r.default, 'number', `${r.attribute}: default ${r.default}`);
    assert.equal(defaultOf(r.attribute), r.default);
  }
  assert.deepEqual([...ATTRIBUTE_NAMES], ATTRIBUTES.map((r) => r.attribute));
  assert.throws(() => defaultOf('no-such-attribute'), /no attribute "no-such-attribute"/);
});

test('the attribute table\'s defaults are the ones the wasm module starts with', async () => {
  const { p, problems } = await openPage(browser.ctx, `${browser.url}no-page-here`);
  const r = await p.evaluate(async () => {
    const { ATTRIBUTES } = await import('/blast-view/attributes.js');
    const m = await import('/pkg/blastfield.js');
    await m.default();
    const canvas = document.createElement('canvas');
    canvas.width = 64; canvas.height = 64;
    document.body.append(canvas);
    // with_gpu: the built-in teapot, cut with the session's defaults (the widget's own start
    // draws it whole and cuts it with the attributes' values instead).
    const view = m.BlastView.with_gpu(await m.GpuContext.create(canvas, 'webgl'));
    const rows = Object.fromEntries(ATTRIBUTES.map((row) => [row.attribute, row]));
    const cut = [rows.pieces.default, rows.seed.default, rows.parts.default];
    const out = {
      rows,
      table: m.parameter_table().map(({ name, default: d }) => ({ name, default: d })),
      unitNames: m.unit_names(),
      requested: view.model_info().requested,
      cutAsTable: view.is_cut_as(...cut),
      // The check can tell: another seed, or the model's parts, is another cut.
      cutAsOtherSeed: view.is_cut_as(cut[0], cut[1] + 1, cut[2]),
      cutAsParts: view.is_cut_as(cut[0], cut[1], !cut[2]),
      mode: view.mode(),
      units: view.units(),
      timeScale: view.time_scale(),
      modelTimeScale: view.model_time_scale(),
    };
    view.free();
    return out;
  });
  await p.close();
  const { rows } = r;
  assert.equal(r.requested, rows.pieces.default, `Rust cuts the teapot into ${r.requested} pieces by default, the pieces attribute says ${rows.pieces.default}`);
  assert.ok(r.cutAsTable, `Rust's default cut is not pieces=${rows.pieces.default} seed=${rows.seed.default} parts=${rows.parts.default}`);
  assert.ok(!r.cutAsOtherSeed && !r.cutAsParts, 'is_cut_as does not tell seeds or parts apart: the check above proves nothing');
  assert.equal(r.mode, rows.mode.default, 'the mode attribute\'s default');
  assert.equal(r.units, rows.units.default, 'the units attribute\'s default');
  assert.ok(r.unitNames.includes(rows.units.default), `${rows.units.default} is not one of ${r.unitNames}`);
  // time-scale="model": the view plays at the model's own pace, as a view does until told otherwise.
  assert.equal(rows['time-scale'].default, 'model');
  assert.ok(Math.abs(r.timeScale - r.modelTimeScale) <= 1e-6 * r.modelTimeScale, `time scale ${r.timeScale} vs the model's ${r.modelTimeScale}`);
  assert.equal(rows.speed.default, 1, 'speed: a multiplier on the model\'s pace, 1 leaving it as it is');
  // Attributes that are parameters of the table (by attribute or property name).
  for (const row of Object.values(rows)) {
    const param = r.table.find((t) => t.name === row.attribute || t.name === row.property);
    if (!param) continue;
    assert.equal(row.type, 'number', `${row.attribute} is the parameter ${param.name}: a number`);
    assert.equal(row.default, param.default, `${row.attribute}: the widget's default ${row.default}, parameter_table()'s ${param.default}`);
  }
  assert.deepEqual(problems.filter((x) => !/404|Not Found/i.test(x)), []);
});
