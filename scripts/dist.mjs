// `npm run dist`: dist/chemoswim/, a self-contained static folder a lab admin copies to a web server
// (the embeddable element, the iframe page, the full demo, an example page, the .wasm and the
// policies), and dist/chemoswim.zip holding the same folder. Builds pkg/ first when it is stale.
//   node scripts/dist.mjs [--out DIR]   (default: dist/ in the repository)
import { cpSync, mkdirSync, readdirSync, readFileSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { join, relative, resolve, sep } from 'node:path';
import { crc32, deflateRawSync } from 'node:zlib';
import { ROOT } from './serve.mjs';
import { build, policyNames } from './build.mjs';

const PKG_FILES = ['chemoswim.js', 'chemoswim_bg.wasm', 'chemoswim_bg_inline.js', 'worker-bundle.js'];

const README = `chemoswim for a web server
==========================

Copy this folder (chemoswim/) to your web server, e.g. as https://YOUR-HOST/chemoswim/.
Open https://YOUR-HOST/chemoswim/ for the example page (it shows the snippets with your URL).

In any page:
  <script type="module" src="https://YOUR-HOST/chemoswim/www/embed.js"></script>
  <chemoswim-demo scene="S4" autoplay controls></chemoswim-demo>
or an iframe:
  <iframe src="https://YOUR-HOST/chemoswim/www/embed.html?scene=S4" width="640" height="360"></iframe>

MIME types: .js text/javascript, .wasm application/wasm, .json application/json, .html text/html.
No COOP/COEP headers are needed. For pages on other origins than this folder, serve it with
  Access-Control-Allow-Origin: *
The Content-Security-Policy a page embedding the element needs (nothing looser):
  script-src https://YOUR-HOST 'wasm-unsafe-eval'; worker-src blob:
(frame-src https://YOUR-HOST for the iframe). Full guide: docs/web.md of the chemoswim package.
`;

/** Copies the files of the static site into `dir/chemoswim/` and returns that folder. */
export function writeSite(dir) {
  const site = join(dir, 'chemoswim');
  rmSync(site, { recursive: true, force: true });
  mkdirSync(join(site, 'pkg', 'policies'), { recursive: true });
  // www/: the element, the iframe page, the demo; not the type declarations nor the Node entry
  cpSync(join(ROOT, 'www'), join(site, 'www'), { recursive: true, filter: (src) => !src.endsWith('.d.ts') && !src.endsWith(`${sep}sdk${sep}node.js`) });
  for (const f of PKG_FILES) cpSync(join(ROOT, 'pkg', f), join(site, 'pkg', f));
  for (const n of policyNames()) {
    cpSync(join(ROOT, 'pkg', 'policies', `${n}.js`), join(site, 'pkg', 'policies', `${n}.js`));
    // the same text as JSON, for the element's `policies` attribute pointed at this folder
    cpSync(join(ROOT, 'assets', 'policies', `${n}.json`), join(site, 'pkg', 'policies', `${n}.json`));
  }
  cpSync(join(ROOT, 'pkg', 'policies', 'index.js'), join(site, 'pkg', 'policies', 'index.js'));
  cpSync(join(ROOT, 'LICENSE'), join(site, 'LICENSE'));
  writeFileSync(join(site, 'README.txt'), README);
  for (const f of ['index.html', 'example.js', 'example.css']) cpSync(join(ROOT, 'scripts', 'dist-example', f), join(site, f));
  return site;
}

function files(dir) {
  const out = [];
  for (const e of readdirSync(dir, { withFileTypes: true }).sort((a, b) => a.name.localeCompare(b.name))) {
    const p = join(dir, e.name);
    if (e.isDirectory()) out.push(...files(p));
    else out.push(p);
  }
  return out;
}

/**
 * A zip (deflate, no extra fields, fixed timestamps so the same input gives the same bytes) of every
 * file under `dir`, with paths relative to `base`.
 */
export function zip(dir, base) {
  const local = [];
  const central = [];
  let offset = 0;
  const DOS_TIME = 0, DOS_DATE = (2026 - 1980) << 9 | 1 << 5 | 1; // 2026-01-01 00:00
  for (const file of files(dir)) {
    const name = Buffer.from(relative(base, file).split(sep).join('/'));
    const data = readFileSync(file);
    const packed = deflateRawSync(data, { level: 9 });
    const method = packed.length < data.length ? 8 : 0;
    const body = method ? packed : data;
    const crc = crc32(data);
    const head = Buffer.alloc(30);
    head.writeUInt32LE(0x04034b50, 0); head.writeUInt16LE(20, 4); head.writeUInt16LE(0x0800, 6); head.writeUInt16LE(method, 8);
    head.writeUInt16LE(DOS_TIME, 10); head.writeUInt16LE(DOS_DATE, 12); head.writeUInt32LE(crc, 14);
    head.writeUInt32LE(body.length, 18); head.writeUInt32LE(data.length, 22); head.writeUInt16LE(name.length, 26); head.writeUInt16LE(0, 28);
    const cen = Buffer.alloc(46);
    cen.writeUInt32LE(0x02014b50, 0); cen.writeUInt16LE(0x031e, 4); cen.writeUInt16LE(20, 6); cen.writeUInt16LE(0x0800, 8); cen.writeUInt16LE(method, 10);
    cen.writeUInt16LE(DOS_TIME, 12); cen.writeUInt16LE(DOS_DATE, 14); cen.writeUInt32LE(crc, 16); cen.writeUInt32LE(body.length, 20);
    cen.writeUInt32LE(data.length, 24); cen.writeUInt16LE(name.length, 28); cen.writeUInt32LE((0o100644 << 16) >>> 0, 38); cen.writeUInt32LE(offset, 42);
    local.push(head, name, body);
    central.push(cen, name);
    offset += head.length + name.length + body.length;
  }
  const cd = Buffer.concat(central);
  const end = Buffer.alloc(22);
  const count = central.length / 2;
  end.writeUInt32LE(0x06054b50, 0); end.writeUInt16LE(count, 8); end.writeUInt16LE(count, 10);
  end.writeUInt32LE(cd.length, 12); end.writeUInt32LE(offset, 16);
  return Buffer.concat([...local, cd, end]);
}

export function dist(out = join(ROOT, 'dist')) {
  build();
  mkdirSync(out, { recursive: true });
  const site = writeSite(out);
  const archive = join(out, 'chemoswim.zip');
  writeFileSync(archive, zip(site, out));
  const n = files(site).length;
  const size = files(site).reduce((s, f) => s + statSync(f).size, 0);
  console.log(`${relative(process.cwd(), site) || site}/: ${n} files, ${(size / 1024 / 1024).toFixed(1)} MiB; ${relative(process.cwd(), archive)}: ${(statSync(archive).size / 1024 / 1024).toFixed(1)} MiB`);
  return { site, archive };
}

if (process.argv[1] && resolve(process.argv[1]) === resolve(new URL(import.meta.url).pathname)) {
  const i = process.argv.indexOf('--out');
  try {
    dist(i > 0 ? resolve(process.argv[i + 1]) : undefined);
  } catch (e) {
    console.error(`scripts/dist.mjs: ${e.message}`);
    process.exit(1);
  }
}
