// The package builds with Vite 7 (bundler entry, the module worker and the .wasm asset) and the built
// app runs in Chromium.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readdirSync, rmSync, mkdtempSync } from 'node:fs';
import { createServer } from 'node:http';
import { readFile } from 'node:fs/promises';
import { join, extname } from 'node:path';
import { tmpdir } from 'node:os';
import { fileURLToPath } from 'node:url';
import { build } from 'vite';
import { chromium } from 'playwright-core';
import { CHROMIUM } from '../browser/helpers.mjs';

const here = fileURLToPath(new URL('.', import.meta.url));

test('a Vite build of a page importing the package', async () => {
  const outDir = mkdtempSync(join(tmpdir(), 'chemoswim-vite-'));
  try {
    await build({ root: join(here, 'app'), logLevel: 'warn', build: { outDir, emptyOutDir: true, target: 'es2022' }, worker: { format: 'es' } });
    const files = readdirSync(join(outDir, 'assets'));
    assert.ok(files.some((f) => f.endsWith('.wasm')), `a .wasm asset is emitted: ${files}`);
    assert.ok(files.some((f) => /worker.*\.js$/.test(f)), `the module worker is emitted as its own chunk: ${files}`);

    // serve the build and run it
    const mime = { '.html': 'text/html', '.js': 'text/javascript', '.wasm': 'application/wasm', '.css': 'text/css' };
    const server = createServer(async (req, res) => {
      const p = join(outDir, decodeURIComponent(new URL(req.url, 'http://x').pathname).replace(/\/$/, '/index.html'));
      try { const b = await readFile(p); res.writeHead(200, { 'content-type': mime[extname(p)] ?? 'application/octet-stream' }); res.end(b); } catch { res.writeHead(404); res.end(); }
    });
    await new Promise((r) => server.listen(0, '127.0.0.1', r));
    const profile = mkdtempSync(join(tmpdir(), 'chemoswim-chromium-'));
    const ctx = await chromium.launchPersistentContext(profile, { executablePath: CHROMIUM, headless: true,
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update', '--no-first-run', '--disable-quic', '--disable-sync'] });
    try {
      const page = await ctx.newPage();
      const errors = [];
      page.on('pageerror', (e) => errors.push(String(e)));
      page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
      await page.goto(`http://127.0.0.1:${server.address().port}/`);
      await page.waitForFunction(() => document.body.dataset.workerSteps === '3', null, { timeout: 30000 });
      assert.equal(await page.title(), 'steps 5');
      assert.deepEqual(errors, []);
    } finally {
      await ctx.close();
      server.close();
      rmSync(profile, { recursive: true, force: true });
    }
  } finally {
    rmSync(outDir, { recursive: true, force: true });
  }
});
