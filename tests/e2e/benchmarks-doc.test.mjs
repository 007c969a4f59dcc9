// BENCHMARKS.md's "Current figures" table against the code that writes
// target/bench-summary.json (no browser, no build): every key that `make bench` or
// `make bench-gpu` can write has a row, and every row names such a key. The keys are read from
// their sources:
//   - benches/*.rs: the criterion ids, group and parameter joined with '_' as
//     scripts/bench_summary.py joins them (`douglas_step_ms/65` → `douglas_step_ms_65`);
//   - benches/model.rs: the baked file's size, written to target/bake-size.json;
//   - benches/gpu.rs: the figures and the adapter written to target/bench-gpu.json (the keys of
//     a `cargo bench` run, not of the quick check `cargo test` runs, which writes nothing);
//   - scripts/bench_summary.py: the keys it derives (ratios of other keys);
//   - tests/e2e/bench.mjs: the keys written to target/bench-browser.json, including those whose
//     names are built in loops (`wasm_fragments_step_ms_${n}`: the loop stops at the first
//     count over 4 ms, so a run writes only the first few of them, but each can be written).
// Names built from loop variables, tuples or function arguments are expanded from those
// sources too; nothing is listed by hand. A name the test cannot expand fails the test, so a
// new way of naming keys is noticed rather than skipped.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, readdirSync } from 'node:fs';

const root = new URL('../../', import.meta.url);
const read = (path) => readFileSync(new URL(path, root), 'utf8');

/** Rust or JavaScript source without its comments (doc comments name ids in other forms). */
const withoutComments = (src) => src.replace(/\/\*[\s\S]*?\*\//g, '').replace(/(^|[^:])\/\/.*$/gm, '$1');

/** The items of a literal list: `21usize, 65, 129` or `'webgl', 'webgpu'` → strings. */
function items(list) {
  return list.split(',').map((s) => s.trim()).filter(Boolean).map((s) => {
    const quoted = s.match(/^(['"])(.*)\1$/);
    if (quoted) return quoted[2];
    const number = s.match(/^(\d[\d_]*)(?:[iu](?:size|8|16|32|64))?$/);
    if (number) return number[1].replaceAll('_', '');
    throw new Error(`not a literal list item: ${s}`);
  });
}

/** The names of a pattern: `n, steps` → ['n', 'steps']. */
const names = (list) => list.split(',').map((s) => s.trim());

/** The tuples of a literal list of tuples: `(65, 50), (129, 20)` or `[65, 20], [129, 5]`. */
const tuples = (list) => [...list.matchAll(/[([]([^()[\]]*)[)\]]/g)].map((m) => items(m[1]));

/**
 * Every name `template` stands for, its `{var}` placeholders replaced by `values(var)` (a list
 * of strings).
 */
function expand(template, values) {
  const m = template.match(/\{(\w+)\}/);
  if (!m) return [template];
  const vs = values(m[1]);
  assert.ok(vs.length, `${template}: no values found for {${m[1]}}`);
  return vs.flatMap((v) => expand(template.replace(m[0], v), values));
}

/**
 * The values of variable `name` where it is used at offset `at` of `src`: those of the last
 * binding before `at` that one of `binders` finds. A binder maps (src, name) to a list of
 * {at, values}, one for each place in src that binds `name`.
 */
function valuesAt(src, name, at, binders) {
  const found = binders.flatMap((b) => b(src, name)).filter((b) => b.at < at).sort((a, b) => a.at - b.at);
  return found.length ? found[found.length - 1].values : [];
}

/** All matches of `pattern` (a regex source, global) in src, with their offsets. */
const all = (src, pattern) => [...src.matchAll(new RegExp(pattern, 'g'))];

/** The string literals passed as argument `at` in the calls of function `fn` in src. */
const literalArguments = (src, fn, at, quote, definition) =>
  all(src, `(?<!${definition} )\\b${fn}\\(((?:[^()]|\\([^()]*\\))*)\\)`)
    .map((m) => m[1].split(',')[at]?.trim())
    .filter((a) => a?.startsWith(quote) && a.endsWith(quote))
    .map((a) => a.slice(1, -1));

/**
 * How a Rust variable gets its values here: a loop over a literal list (`for n in [21, 65]`);
 * an element of tuples bound under `if benching` (`for &(n, steps) in sizes` with
 * `let sizes = if benching { &[(65, 50), (129, 20)] }`, or
 * `let (count, nodes, steps) = if benching { (100_000, 129, 10) }`); a `&str` parameter of a
 * function called with string literals (`cut(c, "teapot", …)`).
 */
const rustBinders = [
  (src, name) => all(src, `for ${name} in \\[([^\\]]*)\\]`).map((m) => ({ at: m.index, values: items(m[1]) })),
  (src, name) => all(src, `for &\\(([^)]*\\b${name}\\b[^)]*)\\) in (\\w+)`).map((m) => {
    const list = src.match(new RegExp(`let ${m[2]}\\b[^=]*= if benching \\{\\s*&\\[([^\\]]*)\\]`));
    return { at: m.index, values: list ? tuples(list[1]).map((t) => t[names(m[1]).indexOf(name)]) : [] };
  }),
  (src, name) => all(src, `let \\(([^)]*\\b${name}\\b[^)]*)\\) = if benching \\{\\s*\\(([^)]*)\\)`)
    .map((m) => ({ at: m.index, values: [items(m[2])[names(m[1]).indexOf(name)]] })),
  (src, name) => all(src, `fn (\\w+)\\(([^)]*\\b${name}: &str[^)]*)\\)`).map((m) => ({
    at: m.index,
    values: literalArguments(src, m[1], m[2].split(',').findIndex((p) => p.trim().startsWith(`${name}:`)), '"', 'fn'),
  })),
];

/**
 * How a JavaScript variable gets its values here: a loop over a literal list
 * (`for (const n of [1000, 2000])`), one over literal pairs (`for (const [n, steps] of
 * [[65, 20], [129, 5]])`), or a parameter of a function called with string literals
 * (`firstFrameParts(auto, '_webgpu')`).
 */
const jsBinders = [
  (src, name) => all(src, `for \\(const ${name} of \\[([^\\]]*)\\]\\)`).map((m) => ({ at: m.index, values: items(m[1]) })),
  (src, name) => all(src, `for \\(const \\[([^\\]]*\\b${name}\\b[^\\]]*)\\] of \\[((?:\\[[^\\]]*\\],?\\s*)+)\\]\\)`)
    .map((m) => ({ at: m.index, values: tuples(m[2]).map((t) => t[names(m[1]).indexOf(name)]) })),
  (src, name) => all(src, `function (\\w+)\\(([^)]*\\b${name}\\b[^)]*)\\)`).map((m) => ({
    at: m.index,
    values: literalArguments(src, m[1], names(m[2]).indexOf(name), "'", 'function'),
  })),
];

/** Criterion ids of one bench file, as bench_summary.py names them. */
function criterionKeys(file) {
  const src = withoutComments(read(file));
  const keys = [];
  const groups = [...src.matchAll(/benchmark_group\("(\w+)"\)([\s\S]*?)\.finish\(\)/g)];
  for (const g of groups) {
    const [, group, body] = g;
    for (const b of body.matchAll(/\.bench_(?:function|with_input)\(\s*((?:[^(),]|\([^()]*\))+),/g)) {
      const id = b[1].trim();
      const values = (v) => (/^\d/.test(v) ? items(v) : valuesAt(body, v, b.index, rustBinders));
      const param = id.match(/^BenchmarkId::from_parameter\((\w+)\)$/);
      const named = id.match(/^BenchmarkId::new\("(\w+)",\s*(\w+)\)$/);
      const literal = id.match(/^"(\w+)"$/);
      if (param) keys.push(...expand(`${group}_{p}`, () => values(param[1])));
      else if (named) keys.push(...expand(`${group}_${named[1]}_{p}`, () => values(named[2])));
      else if (literal) keys.push(`${group}_${literal[1]}`);
      else assert.fail(`${file}: a benchmark in group ${group} whose id this test cannot read: ${id}`);
    }
  }
  const inGroup = (at) => groups.some((g) => at >= g.index && at < g.index + g[0].length);
  for (const c of src.matchAll(/\bc\.bench_function\(\s*([^,]+),/g)) {
    if (inGroup(c.index)) continue;
    const id = c[1].trim();
    const literal = id.match(/^"(\w+)"$/);
    const format = id.match(/^&format!\("(\w*(?:\{\w+\}\w*)*)"\)$/);
    if (literal) keys.push(literal[1]);
    else if (format) keys.push(...expand(format[1], (v) => valuesAt(src, v, c.index, rustBinders)));
    else assert.fail(`${file}: a benchmark whose id this test cannot read: ${id}`);
  }
  return keys;
}

/** The keys benches/model.rs writes to bake-size.json. */
function bakeSizeKeys() {
  const src = withoutComments(read('benches/model.rs'));
  assert.match(src, /join\("bake-size\.json"\)/, 'benches/model.rs no longer writes bake-size.json');
  return [...src.matchAll(/\\"(\w+)\\":/g)].map((m) => m[1]);
}

/** The keys benches/gpu.rs writes to bench-gpu.json. */
function gpuKeys() {
  const src = withoutComments(read('benches/gpu.rs'));
  assert.match(src, /join\("bench-gpu\.json"\)/, 'benches/gpu.rs no longer writes bench-gpu.json');
  const keys = [];
  for (const m of src.matchAll(/\.insert\(\s*([^,]+),/g)) {
    const id = m[1].trim();
    const literal = id.match(/^"(\w+)"\.into\(\)$/);
    const format = id.match(/^format!\("(\w*(?:\{\w+\}\w*)*)"\)$/);
    if (literal) keys.push(literal[1]);
    else if (format) keys.push(...expand(format[1], (v) => valuesAt(src, v, m.index, rustBinders)));
    else assert.fail(`benches/gpu.rs: a key this test cannot read: ${id}`);
  }
  return keys;
}

/** The keys scripts/bench_summary.py derives from others, and the files it merges in. */
function summaryScript() {
  const src = read('scripts/bench_summary.py');
  const keys = [...src.matchAll(/summary\["(\w+)"\]\s*=/g)].map((m) => m[1]);
  for (const m of src.matchAll(/summary\[f"(\w*(?:\{\w+\}\w*)+)"\]\s*=/g)) {
    const binder = (text, name) => all(text, `for ${name} in \\(([^)]*)\\)`).map((l) => ({ at: l.index, values: items(l[1]) }));
    keys.push(...expand(m[1], (v) => valuesAt(src, v, m.index, [binder])));
  }
  const merged = src.match(/for extra in \(([^)]*)\)/);
  assert.ok(merged, 'scripts/bench_summary.py: the list of merged files is not found');
  return { keys, merged: items(merged[1]).sort() };
}

/** The keys tests/e2e/bench.mjs writes to bench-browser.json. */
function browserKeys() {
  const src = withoutComments(read('tests/e2e/bench.mjs')).replace(/\$\{(\w+)\}/g, '{$1}');
  assert.match(src, /bench-browser\.json/, 'tests/e2e/bench.mjs no longer writes bench-browser.json');
  const keys = new Set();
  // Set or read as a property of the objects written: `out.x = …`, `res.x = …`.
  for (const [, k] of src.matchAll(/\b(?:out|res)\.([a-z]\w*)\b/g)) keys.add(k);
  // The keys of the object literals written: `const out = { … }` and each `return { … }`.
  for (const [, body] of src.matchAll(/(?:const out =|return)\s*\{([^{}]*(?:\{\w+\}[^{}]*)*)\}/g)) {
    for (const [, k] of body.matchAll(/(?:^|[\s,])([a-z]\w*):/g)) keys.add(k);
  }
  // Computed names: res[`wasm_fragments_step_ms_${n}`], [`first_frame_ms${suffix}`]: ….
  for (const m of src.matchAll(/\[`(\w*(?:\{\w+\}\w*)+)`\]/g)) {
    for (const k of expand(m[1], (v) => valuesAt(src, v, m.index, jsBinders))) keys.add(k);
  }
  return [...keys];
}

/** Every key the benchmarks can write into target/bench-summary.json, by source. */
function producedKeys() {
  const benches = readdirSync(new URL('benches/', root)).filter((f) => f.endsWith('.rs')).sort();
  const summary = summaryScript();
  assert.deepEqual(summary.merged, ['bake-size.json', 'bench-browser.json', 'bench-gpu.json'],
    'scripts/bench_summary.py merges a file this test does not read the keys of');
  const sources = {
    ...Object.fromEntries(benches.map((f) => [`benches/${f}`, criterionKeys(`benches/${f}`)])),
    'benches/model.rs (bake-size.json)': bakeSizeKeys(),
    'benches/gpu.rs (bench-gpu.json)': gpuKeys(),
    'scripts/bench_summary.py': summary.keys,
    'tests/e2e/bench.mjs': browserKeys(),
  };
  return sources;
}

/** The keys the "Current figures" table of BENCHMARKS.md has rows for, in order. */
function documentedKeys() {
  const doc = read('BENCHMARKS.md');
  const start = doc.search(/^## Current figures\s*$/m);
  assert.ok(start >= 0, 'BENCHMARKS.md has no "## Current figures" section');
  const rest = doc.slice(start).split('\n').slice(1).join('\n');
  const end = rest.search(/^## /m);
  const section = end >= 0 ? rest.slice(0, end) : rest;
  const rows = section.split('\n').filter((l) => l.startsWith('|'));
  assert.ok(rows.length > 2, 'the "Current figures" section has no table');
  return rows.slice(2).map((row) => {
    const first = row.split('|')[1].trim();
    const key = first.match(/^`(\w+)`$/);
    assert.ok(key, `a row of the "Current figures" table whose first cell is not one key: ${row.slice(0, 80)}`);
    return key[1];
  });
}

const sources = producedKeys();
const produced = new Set(Object.values(sources).flat());
const documented = documentedKeys();

test('each source of keys yields keys (the patterns still match the code)', () => {
  for (const [source, keys] of Object.entries(sources)) {
    if (source === 'benches/gpu.rs') continue; // no criterion ids: its keys are those of bench-gpu.json
    assert.ok(keys.length > 0, `no keys read from ${source}`);
  }
});

test('every key the benchmarks write has a row in the Current figures table', () => {
  const rows = new Set(documented);
  const missing = Object.entries(sources).flatMap(([source, keys]) =>
    keys.filter((k) => !rows.has(k)).map((k) => `${k} (${source})`));
  assert.deepEqual([...new Set(missing)], [], 'keys without a row in BENCHMARKS.md');
});

test('every row of the Current figures table names a key the benchmarks write', () => {
  assert.deepEqual(documented.filter((k) => !produced.has(k)), [], 'rows naming no key any source writes');
});

test('no key has two rows', () => {
  assert.deepEqual(documented.filter((k, i) => documented.indexOf(k) !== i), []);
});
