// The front door and the docs: README length and first lines, relative links that resolve, examples
// named in the docs that exist, and no tracked file with a machine path or a path outside the repo.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, readdirSync, statSync, writeFileSync } from 'node:fs';
import { dirname, join, relative, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const ROOT = resolve(fileURLToPath(new URL('../..', import.meta.url)));

function tracked() {
  try {
    return execFileSync('git', ['ls-files', '-z'], { cwd: ROOT, encoding: 'utf8' }).split('\0').filter(Boolean);
  } catch {
    return null; // not a git checkout (an unpacked tarball): nothing to check
  }
}

function markdownFiles() {
  const files = ['README.md', 'results/README.md', 'lab/README.md'];
  for (const dir of ['docs', 'lab']) {
    const walk = (d) => {
      for (const e of readdirSync(join(ROOT, d), { withFileTypes: true })) {
        const p = join(d, e.name);
        if (e.isDirectory()) walk(p);
        else if (e.name.endsWith('.md') && !files.includes(p)) files.push(p);
      }
    };
    walk(dir);
  }
  return files;
}

test('the README is a front door: the two commands first, at most 250 lines', () => {
  const lines = readFileSync(join(ROOT, 'README.md'), 'utf8').split('\n');
  assert.ok(lines.length <= 250, `README.md has ${lines.length} lines`);
  const head = lines.slice(0, 8).join('\n');
  assert.match(head, /^npm start\b/m);
  assert.match(head, /^npm test\b/m);
});

test("the README's JavaScript quick start runs as written", () => {
  const readme = readFileSync(join(ROOT, 'README.md'), 'utf8');
  const section = readme.slice(readme.indexOf('## Quick start: use the package from JavaScript'));
  const code = section.match(/```js\n([\s\S]*?)```/)?.[1];
  assert.ok(code, 'the section has a js block');
  assert.ok(code.trim().split('\n').length <= 12, 'about ten lines');
  // inside the package, so that `import ... from 'chemoswim'` resolves to this checkout
  const dir = join(ROOT, 'tests', 'artifacts');
  mkdirSync(dir, { recursive: true });
  const file = join(dir, 'readme-quick-start.mjs');
  writeFileSync(file, code);
  const out = execFileSync(process.execPath, [file], { cwd: ROOT, encoding: 'utf8', timeout: 120000 });
  const lines = out.trim().split('\n');
  assert.equal(lines.length, 10, out);
  for (const l of lines) assert.match(l, /^t = \d+: \d+\.\d\d L from the source$/);
});

test('every relative link in the docs resolves', () => {
  const missing = [];
  for (const file of markdownFiles()) {
    const text = readFileSync(join(ROOT, file), 'utf8').replace(/```[\s\S]*?```/g, '');
    for (const [, target] of text.matchAll(/\]\(([^)\s]+)\)/g)) {
      if (/^[a-z]+:/i.test(target) || target.startsWith('#')) continue;
      const path = resolve(ROOT, dirname(file), target.split('#')[0]);
      if (!existsSync(path)) missing.push(`${file}: ${target}`);
    }
  }
  assert.deepEqual(missing, []);
});

test('every example the docs run exists', () => {
  const cargo = readFileSync(join(ROOT, 'Cargo.toml'), 'utf8');
  const declared = new Set([...cargo.matchAll(/\[\[example\]\]\s*name\s*=\s*"([^"]+)"\s*path\s*=\s*"([^"]+)"/g)].map((m) => {
    assert.ok(existsSync(join(ROOT, m[2])), `Cargo.toml: example ${m[1]} at ${m[2]}`);
    return m[1];
  }));
  // a lab record kept as a patch declares its diagnostic in the patch's Cargo.toml hunk
  const labFiles = readdirSync(join(ROOT, 'lab'), { recursive: true }).map((p) => join('lab', p));
  const patched = new Set(labFiles.filter((p) => p.endsWith('.patch'))
    .flatMap((p) => [...readFileSync(join(ROOT, p), 'utf8').matchAll(/^\+name = "([^"]+)"$/gm)].map((m) => m[1])));
  const exists = (name) => declared.has(name) || patched.has(name) || existsSync(join(ROOT, 'examples', `${name}.rs`));
  const missing = [];
  for (const file of [...markdownFiles(), ...labFiles.filter((p) => p.endsWith('.sh'))]) {
    const text = readFileSync(join(ROOT, file), 'utf8');
    for (const [, name] of text.matchAll(/--example\s+([a-z][a-z0-9_]*)\b/g)) if (!exists(name)) missing.push(`${file}: ${name}`);
  }
  assert.deepEqual(missing, []);
});

test('no tracked file holds a machine path or a path outside the repository', (t) => {
  const files = tracked();
  if (!files) return t.skip('not a git checkout');
  // built from pieces so that this file does not match itself
  const machine = new RegExp(`/(${['wo' + 'rk', 'ro' + 'ot', 'ho' + 'me'].join('|')})/`);
  const outside = '..' + '/shared';
  const bad = [];
  for (const f of files) {
    if (f.endsWith('.lock') || f.endsWith('package-lock.json')) continue;
    const p = join(ROOT, f);
    if (!existsSync(p) || !statSync(p).isFile()) continue;
    const text = readFileSync(p, 'utf8');
    if (text.includes('\0')) continue; // binary
    text.split('\n').forEach((line, i) => {
      if (machine.test(line) || line.includes(outside)) bad.push(`${relative(ROOT, p)}:${i + 1}`);
    });
  }
  assert.deepEqual(bad, []);
});

test('no tracked file is one that .gitignore ignores', (t) => {
  if (!tracked()) return t.skip('not a git checkout');
  const ignored = execFileSync('git', ['ls-files', '-ci', '--exclude-standard'], { cwd: ROOT, encoding: 'utf8' });
  assert.equal(ignored.trim(), '');
});
