// The page script of embed.html: one full-window <chemoswim-demo> configured from the query string
// (scene, controls=0, autoplay=0, speed, wasm, policies). A module file, not an inline script, so the
// page runs under a CSP without 'unsafe-inline'.
import './embed.js';

const q = new URLSearchParams(location.search);
const sheet = new CSSStyleSheet();
sheet.replaceSync('html, body { margin: 0; height: 100%; } chemoswim-demo { height: 100vh; aspect-ratio: auto; border: 0; border-radius: 0; }');
document.adoptedStyleSheets = [...document.adoptedStyleSheets, sheet];

// opened as a page of its own, an empty icon saves the browser's /favicon.ico request; in an iframe
// no icon is loaded, and none is declared (a strict CSP's img-src would report it)
if (window.top === window) document.head.append(Object.assign(document.createElement('link'), { rel: 'icon', href: 'data:,' }));

const el = document.createElement('chemoswim-demo');
el.id = 'demo';
if (q.get('controls') !== '0') el.setAttribute('controls', '');
if (q.get('autoplay') !== '0') el.setAttribute('autoplay', '');
if (q.get('speed')) el.setAttribute('speed', q.get('speed'));
// wasm and policies only from this page's own origin: a link must not make the page run another site's module
for (const name of ['wasm', 'policies']) {
  const v = q.get(name);
  if (!v) continue;
  const url = new URL(v, location.href);
  if (url.origin === location.origin) el.setAttribute(name, url.href);
  else console.error(`embed.html: ignoring ${name}=${v}: not on this page's origin (${location.origin})`);
}
el.setAttribute('scene', q.get('scene') ?? 'S1');
document.body.append(el);
