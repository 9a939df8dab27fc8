// examples/embed.html, the page the README points embedders to: the element loads, animates and
// reloads on a new scene; the iframe form runs too; no console errors.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { setup, canvasSignature, diff, ARTIFACTS } from './helpers.mjs';

let env;
before(async () => { env = await setup(); });
after(async () => { await env?.close(); });

test('examples/embed.html: the element runs, switches scene, and the iframe runs', async () => {
  const { page, errors } = await env.page('/examples/embed.html');
  await page.waitForFunction(() => document.querySelector('#demo')?.running, null, { timeout: 30000 });
  assert.match(await page.textContent('#status'), /finds a static source/);
  await page.waitForTimeout(500);
  const a = await canvasSignature(page, 'canvas', '#demo');
  await page.waitForTimeout(1200);
  const b = await canvasSignature(page, 'canvas', '#demo');
  assert.ok(diff(a, b) > 500, 'the embedded canvas animates');

  await page.selectOption('#scene', 'S12');
  await page.waitForFunction(() => /constriction/.test(document.querySelector('#status').textContent), null, { timeout: 30000 });
  const title = await page.evaluate(() => document.querySelector('#demo').shadowRoot.querySelector('.title').textContent);
  assert.match(title, /^S12/);

  const frame = page.frameLocator('iframe');
  await frame.locator('chemoswim-demo').waitFor({ timeout: 30000 });
  const iframe = page.frames().find((f) => f.url().includes('/www/embed.html'));
  assert.ok(iframe, 'the iframe loads www/embed.html');
  await iframe.waitForFunction(() => document.querySelector('chemoswim-demo')?.running, null, { timeout: 30000 });
  await page.waitForTimeout(500);
  await page.screenshot({ path: join(ARTIFACTS, 'examples-embed.png'), fullPage: true });
  assert.deepEqual(errors, []);
  await page.close();
});
