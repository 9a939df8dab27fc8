// Shared setup of the browser tests: the demo server on a free port and Debian's Chromium, headless.
import { chromium } from 'playwright-core';
import { mkdtempSync, mkdirSync, rmSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { serve, ROOT } from '../../scripts/serve.mjs';

export const ARTIFACTS = join(ROOT, 'tests', 'artifacts');
export const CHROMIUM = process.env.CHROMIUM ?? ['/usr/bin/chromium', '/usr/bin/chromium-browser'].find(existsSync);

export async function setup() {
  mkdirSync(ARTIFACTS, { recursive: true });
  const server = await serve({ port: 0, quiet: true });
  const userDataDir = mkdtempSync(join(tmpdir(), 'chemoswim-chromium-'));
  // a fresh profile per run (playwright wants it as launchPersistentContext's argument)
  const browser = await chromium.launchPersistentContext(userDataDir, {
    executablePath: CHROMIUM,
    headless: true,
    viewport: { width: 1280, height: 800 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
      '--no-first-run', '--disable-quic', '--disable-sync'],
  });
  return {
    server, browser, url: server.url,
    async page(path, { width = 1280, height = 800 } = {}) {
      const page = await browser.newPage();
      await page.setViewportSize({ width, height });
      const errors = [];
      page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
      page.on('pageerror', (e) => errors.push(String(e)));
      await page.goto(server.url + path);
      return { page, errors };
    },
    async close() {
      await browser.close();
      await new Promise((r) => server.close(r));
      rmSync(userDataDir, { recursive: true, force: true });
    },
  };
}

/** Sum of absolute RGB differences between two canvas snapshots (PNG data URLs decoded in the page). */
export async function canvasSignature(page, selector, root = null) {
  return page.evaluate(([sel, rootSel]) => {
    const scope = rootSel ? document.querySelector(rootSel).shadowRoot : document;
    const c = scope.querySelector(sel);
    const g = document.createElement('canvas');
    g.width = 64; g.height = 36;
    g.getContext('2d').drawImage(c, 0, 0, 64, 36);
    return Array.from(g.getContext('2d').getImageData(0, 0, 64, 36).data);
  }, [selector, root]);
}

export const diff = (a, b) => a.reduce((s, v, i) => s + Math.abs(v - b[i]), 0);
export const percentile = (xs, p) => { const s = [...xs].sort((a, b) => a - b); return s[Math.min(s.length - 1, Math.floor(p * s.length))]; };
