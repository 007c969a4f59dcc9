// The Khronos glTF validator on a baked blast: `blastfield bake` writes a small .glb into a
// temporary folder and `validateBytes` must report no errors. The CLI is taken from
// BLASTFIELD_BIN, else $CARGO_TARGET_DIR/release/blastfield, else target/release/blastfield.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

const require = createRequire(import.meta.url);
const validator = require('gltf-validator');

const bin =
  process.env.BLASTFIELD_BIN ||
  join(process.env.CARGO_TARGET_DIR || 'target', 'release', 'blastfield');

test('a baked blast passes the Khronos glTF validator', async () => {
  assert.ok(existsSync(bin), `no blastfield binary at ${bin} (cargo build --release, or set BLASTFIELD_BIN)`);
  const dir = mkdtempSync(join(tmpdir(), 'blastfield-bake-'));
  try {
    const out = join(dir, 'blast.glb');
    execFileSync(bin, ['bake', 'teapot', '--pieces', '20', '--seconds', '1', '--out', out], {
      stdio: ['ignore', 'pipe', 'inherit'],
    });
    const bytes = new Uint8Array(readFileSync(out));
    const report = await validator.validateBytes(bytes, { maxIssues: 100 });
    const { numErrors, numWarnings, numInfos, numHints, messages } = report.issues;
    console.log(
      `validator ${report.validatorVersion}: ${bytes.length} bytes, ${numErrors} errors, ` +
        `${numWarnings} warnings, ${numInfos} infos, ${numHints} hints`,
    );
    for (const m of messages.slice(0, 10)) console.log(`  ${m.code} ${m.pointer ?? ''}: ${m.message}`);
    assert.equal(numErrors, 0, JSON.stringify(messages.slice(0, 10)));
    assert.ok(report.info.animationCount === 1, 'one animation');
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});
