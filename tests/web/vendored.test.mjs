// The page's vendored uPlot is byte for byte the package the lockfile pins (and its licence).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';

const source = process.env.SHAKE_SOURCE_DIR;
const vendor = path.join(source, 'daemon', 'web', 'page', 'vendor');
const pkg = path.join(source, 'tests', 'web', 'node_modules', 'uplot');

test('the vendored uPlot is the locked package', () => {
  const lock = JSON.parse(readFileSync(path.join(source, 'tests', 'web', 'package-lock.json'), 'utf8'));
  const locked = lock.packages['node_modules/uplot'].version;
  assert.equal(JSON.parse(readFileSync(path.join(pkg, 'package.json'), 'utf8')).version, locked);
  assert.match(readFileSync(path.join(vendor, 'README.md'), 'utf8'), new RegExp(`\\| ${locked.replaceAll('.', '\\.')} \\|`));
  for (const [mine, theirs] of [['uPlot.iife.min.js', 'dist/uPlot.iife.min.js'],
    ['uPlot.min.css', 'dist/uPlot.min.css'], ['LICENSE.uPlot', 'LICENSE']]) {
    assert.ok(readFileSync(path.join(vendor, mine)).equals(readFileSync(path.join(pkg, theirs))), mine);
  }
  assert.ok(createRequire(import.meta.url).resolve('playwright-core'));
});
