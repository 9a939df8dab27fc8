// Browser test of the demo's view, scene by scene: for every gallery scene, at the default speed and at
// the maximum speed, the robot is inside the canvas after 1, 5 and 20 s, by the renderer's own state
// (the robot's nodes mapped to canvas pixels) and by the screenshot's content (pixels of the robot's
// colour where the state says the robot is; a concentration map of many colours, not one saturated
// colour; no map inside the walls; the colour bar drawn) and in the page screenshot taken right after
// (the robot's colour is on screen). The default-speed pages run all at once, the max-speed ones a few
// at a time (each worker then takes a core); the last
// screenshot of each scene goes to tests/artifacts/view-<scene>-<speed>.png.
//   CHEMOSWIM_VIEW_PAGES=n   max-speed pages at once (default 4)
//   CHEMOSWIM_VIEW_SCENES=S1,S12   only these scenes
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { inflateSync } from 'node:zlib';
import { setup, ARTIFACTS } from './helpers.mjs';
import {
  viridis, colourScale, blendScale, scalePosition, niceTicks, scaleTicks, formatValue, fluidRegion, frameBox, scaleBarLength, ROBOT_RGB,
} from '../../www/render.js';

const SAMPLES = [1, 5, 20]; // seconds after the scene starts playing
const PAGES = Math.max(1, Number(process.env.CHEMOSWIM_VIEW_PAGES ?? 4));
const ONLY = (process.env.CHEMOSWIM_VIEW_SCENES ?? '').split(',').filter(Boolean);

// ---- pure helpers of the renderer (no browser) -----------------------------------------------------

test('the colour scale follows the visible range (percentiles): log for point sources, by rank for the channel', () => {
  const vals = Array.from({ length: 1000 }, (_, i) => 1 / (4 * Math.PI * (0.01 + i / 100))); // 1/r from 0.01 to 10 L
  const s = colourScale(vals, 'log');
  // the singular top is cut at the 99th percentile, not at the maximum
  assert.ok(s.hi < Math.log10(Math.max(...vals)) - 0.5, JSON.stringify(s));
  assert.ok(Math.abs(s.lo - Math.log10(vals[980])) < 0.02, JSON.stringify(s));
  assert.equal(scalePosition({ kind: 'log', lo: -2, hi: 0 }, 0.1), 0.5);
  assert.equal(scalePosition({ kind: 'log', lo: -2, hi: 0 }, 0), 0);
  assert.equal(colourScale([], 'log'), null);
  assert.equal(colourScale([0, -1, NaN], 'log'), null, 'no positive value: nothing to show on a log scale');
  // a channel-like field: half of it within 5% of 1, the rest spread over 0..0.5
  const ch = [...Array.from({ length: 500 }, (_, i) => 0.5 * i / 500), ...Array.from({ length: 500 }, (_, i) => 0.95 + 0.05 * i / 500)];
  const r = colourScale(ch, 'rank');
  assert.equal(r.kind, 'rank');
  const pos = (c) => scalePosition(r, c);
  assert.ok(Math.abs(pos(0.5) - 0.5) < 0.03, `the median lands mid-bar (${pos(0.5)})`);
  assert.ok(pos(0.975) - pos(0.95) > 0.2, 'the nearly uniform half still spans a good part of the bar');
  for (let i = 1; i < 100; i++) assert.ok(pos(i / 100) >= pos((i - 1) / 100), 'monotone');
  assert.equal(pos(-1), 0); assert.equal(pos(2), 1);
  const b = blendScale(r, colourScale(ch.map((c) => c / 2), 'rank'), 0.5);
  assert.ok(b.q.length === r.q.length && b.hi < r.hi && b.hi > r.hi / 2);
});

test('viridis runs from dark purple to yellow, monotone in lightness', () => {
  const lum = (c) => 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
  assert.deepEqual(viridis(0), [68, 1, 84]);
  assert.deepEqual(viridis(1), [253, 231, 37]);
  for (let i = 1; i <= 50; i++) assert.ok(lum(viridis(i / 50)) > lum(viridis((i - 1) / 50)), `lightness rises at ${i / 50}`);
  // the robot's colour is far from every map colour
  for (let i = 0; i <= 50; i++) assert.ok(dist(viridis(i / 50), ROBOT_RGB) > 120, `robot colour vs viridis(${i / 50})`);
});

test('ticks, labels and the scale bar are round numbers', () => {
  assert.deepEqual(niceTicks(0, 1, 4), [0, 0.25, 0.5, 0.75, 1]);
  assert.deepEqual(scaleTicks({ kind: 'log', lo: -3, hi: -0.5 }), [1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3]);
  assert.deepEqual(scaleTicks(colourScale(Array.from({ length: 101 }, (_, i) => i / 100), 'rank'), 4), [0.02, 0.26, 0.51, 0.75, 0.99]);
  assert.equal(formatValue(0.0123456), '0.0123');
  assert.equal(formatValue(0.00025), '2.5e-4');
  assert.equal(scaleBarLength(200, 160), 0.5);
  assert.equal(scaleBarLength(60, 160), 2);
});

test('the fluid of a channel lies between its walls; free space is all fluid', () => {
  const top = [[-4, 2], [4, 2]];
  const bottom = Array.from({ length: 81 }, (_, i) => { const x = -4 + i / 10; return [x, Math.abs(x) < 1 ? 0.85 * (1 + Math.cos(Math.PI * x)) : 0]; });
  const r = fluidRegion([top, bottom]);
  assert.ok(r.channel);
  assert.ok(r.contains(-2, 1) && r.contains(0, 1.8));
  assert.ok(!r.contains(0, 1.5) && r.solid(0, 1.5), 'inside the bump');
  assert.ok(r.solid(0, 2.3) && r.solid(-3, -0.2), 'beyond the walls');
  assert.ok(!r.contains(5, 1) && !r.solid(5, 1), 'past the ends: neither');
  assert.ok(fluidRegion([]).contains(100, -100));
});

test('framing puts a box in the middle of the safe area', () => {
  const v = frameBox([0, 0, 4, 0], { canvasW: 1000, canvasH: 500, insets: { l: 0, r: 0, t: 100, b: 0 }, pad: 0.5, minWidth: 3 });
  assert.ok(Math.abs(v.width - 5) < 1e-9, `width ${v.width}`);
  assert.ok(Math.abs(v.center[0] - 2) < 1e-9);
  // the safe area's centre is 50 px below the canvas centre: the view centre sits 50 px (0.25 L) above the box
  assert.ok(Math.abs(v.center[1] - 0.25) < 1e-9, `center ${v.center}`);
});

// ---- the scenes in Chromium ------------------------------------------------------------------------

function dist(a, b) { return Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

/** Decodes an 8-bit RGB or RGBA, non-interlaced PNG (what Chromium's screenshots are). */
function decodePng(buf) {
  let p = 8, w = 0, h = 0, type = 0;
  const idat = [];
  while (p < buf.length) {
    const len = buf.readUInt32BE(p), kind = buf.toString('latin1', p + 4, p + 8), body = buf.subarray(p + 8, p + 8 + len);
    if (kind === 'IHDR') {
      w = body.readUInt32BE(0); h = body.readUInt32BE(4); type = body[9];
      if (body[8] !== 8 || (type !== 2 && type !== 6) || body[12] !== 0) throw new Error(`unsupported PNG (depth ${body[8]}, colour type ${type}, interlace ${body[12]})`);
    } else if (kind === 'IDAT') idat.push(body);
    else if (kind === 'IEND') break;
    p += 12 + len;
  }
  const bpp = type === 6 ? 4 : 3, stride = w * bpp;
  const raw = inflateSync(Buffer.concat(idat));
  const out = new Uint8Array(w * h * 3);
  let prev = new Uint8Array(stride), cur = new Uint8Array(stride);
  for (let y = 0; y < h; y++) {
    const f = raw[y * (stride + 1)];
    const line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let i = 0; i < stride; i++) {
      const a = i >= bpp ? cur[i - bpp] : 0, b = prev[i], c = i >= bpp ? prev[i - bpp] : 0;
      let v = line[i];
      if (f === 1) v += a;
      else if (f === 2) v += b;
      else if (f === 3) v += (a + b) >> 1;
      else if (f === 4) { const pp = a + b - c, pa = Math.abs(pp - a), pb = Math.abs(pp - b), pc = Math.abs(pp - c); v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c; }
      cur[i] = v & 255;
    }
    for (let x = 0; x < w; x++) for (let k = 0; k < 3; k++) out[3 * (y * w + x) + k] = cur[x * bpp + k];
    [prev, cur] = [cur, prev];
  }
  return { width: w, height: h, rgb: out, at(x, y) { const i = 3 * (Math.min(h - 1, Math.max(0, Math.round(y))) * w + Math.min(w - 1, Math.max(0, Math.round(x)))); return [out[i], out[i + 1], out[i + 2]]; } };
}

function robotPixels(shot) {
  let n = 0;
  for (let i = 0; i < shot.rgb.length; i += 3) if (dist([shot.rgb[i], shot.rgb[i + 1], shot.rgb[i + 2]], ROBOT_RGB) < 60) n++;
  return n;
}

/** Everything one sample checks, from the renderer's state and the canvas pixels of that frame. */
function check(label, info, shot, hasField) {
  const k = shot.width / info.width; // screenshot pixels per canvas pixel
  const problems = [];
  // 1. the state: every node of the robot inside the canvas
  if (!info.robotInside) problems.push(`robot nodes outside the canvas: ${JSON.stringify(info.robot.filter(([x, y]) => x < 0 || y < 0 || x > info.width || y > info.height).map((p) => p.map(Math.round)))}`);
  // 2. the screenshot: pixels of the robot's colour, and where the state says the robot is
  const xs = info.robot.map((p) => p[0] * k), ys = info.robot.map((p) => p[1] * k);
  const box = [Math.min(...xs) - 12, Math.min(...ys) - 12, Math.max(...xs) + 12, Math.max(...ys) + 12];
  let robotPx = 0, inBox = 0;
  for (let y = 0; y < shot.height; y++) for (let x = 0; x < shot.width; x++) {
    const i = 3 * (y * shot.width + x);
    if (dist([shot.rgb[i], shot.rgb[i + 1], shot.rgb[i + 2]], ROBOT_RGB) < 60) {
      robotPx++;
      if (x >= box[0] && x <= box[2] && y >= box[1] && y <= box[3]) inBox++;
    }
  }
  if (robotPx < 20) problems.push(`only ${robotPx} pixels of the robot's colour on the canvas`);
  else if (inBox < 0.9 * robotPx) problems.push(`${robotPx - inBox} of ${robotPx} robot-coloured pixels away from the robot's nodes`);
  // 3. the concentration map: many colours over the fluid, not one (saturated) colour; none in the walls
  let field = null;
  if (hasField) {
    const bins = new Map();
    let saturated = 0;
    for (const [x, y] of info.fluid) {
      const c = shot.at(x * k, y * k);
      if (dist(c, viridis(0)) < 25 || dist(c, viridis(1)) < 25) saturated++;
      const key = c.map((v) => v >> 5).join(',');
      bins.set(key, (bins.get(key) ?? 0) + 1);
    }
    const n = info.fluid.length;
    const top = Math.max(0, ...bins.values());
    const many = [...bins.values()].filter((v) => v >= 0.01 * n).length;
    field = { samples: n, colours: many, top: n ? top / n : 0, saturated: n ? saturated / n : 0 };
    if (n < 50) problems.push(`only ${n} fluid sample points in view`);
    else {
      if (field.top > 0.6) problems.push(`one colour covers ${(100 * field.top).toFixed(0)}% of the fluid`);
      if (field.colours < 4) problems.push(`only ${field.colours} distinct colours over the fluid`);
      // (past the channel's throat C is within 5% of the patch's 1 everywhere: a truthful yellow half)
      if (field.saturated > 0.65) problems.push(`${(100 * field.saturated).toFixed(0)}% of the fluid at an end of the colour map`);
    }
    // the colour bar: dark purple at its left end, yellow at its right end
    const cb = info.legends?.colourBar;
    if (!cb) problems.push('no colour bar');
    else {
      const y = (cb[1] + cb[3] / 2) * k;
      const left = shot.at((cb[0] + 3) * k, y), right = shot.at((cb[0] + cb[2] - 3) * k, y);
      if (dist(left, viridis(0)) > 40 || dist(right, viridis(1)) > 40) problems.push(`the colour bar's ends are ${left} and ${right}`);
    }
    if (!info.legends?.concentrationLabel?.includes('concentration C')) problems.push(`colour bar title ${info.legends?.concentrationLabel}`);
  }
  if (info.channel) {
    // the constriction's concentration is the grid solve's, relative to the source patch
    // (`config.constriction` of the scene): its title says so
    if (hasField && !info.legends?.concentrationLabel?.includes('C / C\u2080')) problems.push(`channel colour bar title ${info.legends?.concentrationLabel}`);
    let coloured = 0;
    for (const [x, y] of info.solid) { const c = shot.at(x * k, y * k); if (Math.max(...c) - Math.min(...c) > 24) coloured++; }
    if (coloured > 0) problems.push(`${coloured} of ${info.solid.length} points inside the walls are coloured`);
    field = { ...field, solid: info.solid.length };
  }
  return { label, robotPx, field, problems };
}

let env;
before(async () => { env = await setup(); });
after(async () => { await env?.close(); });

async function runScene(movie, speed) {
  const { page, errors } = await env.page(`/www/#scene=${encodeURIComponent(movie)}${speed === 'max' ? '&speed=max' : ''}`);
  try {
    try {
      await page.waitForFunction(() => window.chemoswim?.ui?.running && window.chemoswim.ui.latest?.running, null, { timeout: 180000 });
    } catch (e) {
      const st = await page.textContent('#status').catch(() => '?');
      return { movie, speed, samples: [], errors: [...errors, `did not start playing within 180 s (status: ${st})`] };
    }
    const t0 = Date.now();
    const m0 = await page.evaluate(() => window.chemoswim.ui.latest.metrics.steps);
    const out = [];
    for (const s of SAMPLES) {
      await page.waitForTimeout(Math.max(0, t0 + s * 1000 - Date.now()));
      // the renderer's state and the canvas pixels of the same frame (one task: no frame drawn between)
      const { info, canvasPng } = await page.evaluate(() => {
        const ui = window.chemoswim.ui;
        const info = { ...window.chemoswim.renderer.inspect(), metrics: ui.latest.metrics, hasField: Boolean(ui.latest.sources?.length && ui.latest.concentration) };
        return { info, canvasPng: document.querySelector('#view').toDataURL('image/png') };
      });
      // and what the page shows a moment later (the camera has moved a little meanwhile)
      const clip = await page.evaluate(() => { const c = document.querySelector('#view'); const r = c.getBoundingClientRect(); return { x: r.left + c.clientLeft, y: r.top + c.clientTop, width: c.clientWidth, height: c.clientHeight }; });
      const png = await page.screenshot({ clip });
      if (s === SAMPLES[SAMPLES.length - 1]) writeFileSync(join(ARTIFACTS, `view-${movie.replace(/[^\w]+/g, '')}-${speed}.png`), png);
      const label = `${movie} ${speed} ${s} s`;
      const r = check(label, info, decodePng(Buffer.from(canvasPng.split(',')[1], 'base64')), info.hasField);
      const seen = robotPixels(decodePng(png));
      if (seen < 20) r.problems.push(`only ${seen} pixels of the robot's colour in the page screenshot`);
      r.at = s;
      r.elapsed = (Date.now() - t0) / 1000; // a loaded machine samples late: say when it did
      r.steps = info.metrics.steps - m0;
      r.time = info.metrics.time;
      r.camera = info.camera;
      out.push(r);
    }
    return { movie, speed, samples: out, errors: [...errors] };
  } finally {
    await page.close();
  }
}

async function pool(jobs, n) {
  const results = [];
  let next = 0;
  await Promise.all(Array.from({ length: Math.min(n, jobs.length) }, async () => {
    while (next < jobs.length) { const j = jobs[next++]; results.push(await j()); }
  }));
  return results;
}

test('every gallery scene keeps the robot in view at the default and the maximum speed, with a readable map', async () => {
  const { page } = await env.page('/www/#autoplay=0');
  await page.waitForFunction(() => window.chemoswim?.ui?.list?.length, null, { timeout: 60000 });
  const movies = (await page.evaluate(() => window.chemoswim.ui.list.map((p) => p.movie))).filter((m) => !ONLY.length || ONLY.includes(m));
  await page.close();
  assert.ok(ONLY.length || movies.length >= 13, `${movies.length} gallery scenes`);
  const t0 = Date.now();
  // at the default speed a worker needs a few per cent of a core: every scene at once; at the maximum
  // speed each worker takes a whole core: a few at a time
  const results = [
    ...(await pool(movies.map((m) => () => runScene(m, 'default')), movies.length)),
    ...(await pool(movies.map((m) => () => runScene(m, 'max')), PAGES)),
  ];
  const problems = [];
  for (const r of results.sort((a, b) => (a.speed + a.movie).localeCompare(b.speed + b.movie))) {
    const last = r.samples[r.samples.length - 1];
    if (!last) { problems.push(...r.errors.map((e) => `${r.movie} ${r.speed}: ${e}`)); continue; }
    console.log(`# ${r.movie.padEnd(8)} ${r.speed.padEnd(7)} ${r.samples.map((s) => `${s.at} s: ${s.robotPx} robot px`).join(', ')}; ${last.steps} steps by the last sample (${last.elapsed.toFixed(0)} s, t = ${last.time.toFixed(0)}), camera ${last.camera}${last.field ? `, fluid: ${last.field.colours} colours, top ${(100 * (last.field.top ?? 0)).toFixed(0)}%, ends ${(100 * (last.field.saturated ?? 0)).toFixed(0)}%${last.field.solid != null ? `, ${last.field.solid} wall points` : ''}` : ''}`);
    for (const s of r.samples) for (const p of s.problems) problems.push(`${s.label}: ${p}`);
    for (const e of r.errors) problems.push(`${r.movie} ${r.speed}: console error ${e}`);
  }
  console.log(`# ${results.length} scene runs (default speed: all at once; max: ${PAGES} pages at once) in ${((Date.now() - t0) / 1000).toFixed(0)} s`);
  assert.deepEqual(problems, []);
});

test('the camera glides with a swimming robot: no back-and-forth with its stroke', async () => {
  for (const movie of ['S1', 'S3']) {
    const { page, errors } = await env.page(`/www/#scene=${movie}`);
    await page.waitForFunction(() => window.chemoswim?.ui?.running && window.chemoswim.ui.latest?.running, null, { timeout: 120000 });
    await page.waitForTimeout(1500);
    // the view centre at every animation frame for 3 s
    const path = await page.evaluate(() => new Promise((ok) => {
      const st = window.chemoswim.renderer.state, pts = [], t0 = performance.now();
      const f = () => { pts.push([st.center[0], st.center[1], st.width]); if (performance.now() - t0 < 3000) requestAnimationFrame(f); else ok(pts); };
      requestAnimationFrame(f);
    }));
    // a reversal: the view moves one way, then the other, each by a visible step (0.2% of its width
    // per frame, about 2 pixels here); following the stroke's wiggle would give one per half stroke
    const reversals = [0, 1].map((k) => {
      let last = 0, n = 0;
      for (let i = 1; i < path.length; i++) {
        const d = path[i][k] - path[i - 1][k];
        if (Math.abs(d) < 2e-3 * path[i][2]) continue;
        if (last && Math.sign(d) !== last) n++;
        last = Math.sign(d);
      }
      return n;
    });
    console.log(`# ${movie} default speed: ${path.length} frames in 3 s, camera reversals x ${reversals[0]}, y ${reversals[1]}`);
    assert.ok(path.length > 30, `${path.length} frames`);
    assert.ok(reversals.every((n) => n <= 2), `${movie}: the view goes back and forth (${reversals})`);
    assert.deepEqual(errors, []);
    await page.close();
  }
});
