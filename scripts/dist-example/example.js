// The example page of dist/chemoswim/: a scene picker for the element and the snippets with this
// server's own address.
const here = new URL('.', location.href).href;
const demo = document.getElementById('demo');
const pick = document.getElementById('scene');

document.getElementById('snippet-element').textContent =
  `<script type="module" src="${here}www/embed.js"></script>\n\n<chemoswim-demo scene="S4" autoplay controls></chemoswim-demo>`;
document.getElementById('snippet-iframe').textContent =
  `<iframe src="${here}www/embed.html?scene=S4&controls=1" width="640" height="360" style="border:0" title="chemoswim"></iframe>`;

demo.addEventListener('load', async () => {
  if (pick.options.length > 1) return;
  const scenes = (await demo.client.presets()).filter((p) => /^S\d+$/.test(p.movie)).sort((a, b) => a.movie.slice(1) - b.movie.slice(1));
  pick.replaceChildren(...scenes.map((p) => new Option(`${p.movie}: ${p.title}`, p.movie, false, p.movie === demo.getAttribute('scene'))));
  const about = () => { document.getElementById('about').textContent = scenes.find((p) => p.movie === pick.value)?.description ?? ''; };
  pick.onchange = () => { demo.setAttribute('scene', pick.value); about(); };
  about();
});
