// The .d.ts files declare exactly what the entry points export at run time: a value export missing
// from the declarations (or declared but absent) fails here, before TypeDoc documents the wrong API.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';

const root = new URL('../../', import.meta.url);
const read = (path) => readFileSync(new URL(path, root), 'utf8');

/** Value (not type-only) exports of a declaration or module file, following `export * from`. */
function declaredValues(path) {
  const text = read(path);
  const names = new Set();
  for (const m of text.matchAll(/^export (?:declare )?(?:abstract )?(?:function|class|const|let|var) (\w+)/gm)) names.add(m[1]);
  for (const m of text.matchAll(/^export \{([^}]*)\}/gm)) {
    for (const part of m[1].split(',')) {
      const name = part.trim().split(/\s+as\s+/).pop();
      if (name && !part.trim().startsWith('type ')) names.add(name);
    }
  }
  for (const m of text.matchAll(/^export \* from '([^']+)'/gm)) {
    const target = new URL(m[1].replace(/\.js$/, path.endsWith('.d.ts') ? '.d.ts' : '.js'), new URL(path, root));
    for (const n of declaredValues(target.pathname.slice(new URL(root).pathname.length))) names.add(n);
  }
  return names;
}

const sorted = (s) => [...s].sort();

for (const entry of ['www/sdk/node', 'www/sdk/index', 'www/sdk/client', 'www/sdk/worker-core']) {
  test(`${entry}.d.ts declares the run-time exports of ${entry}.js`, async () => {
    const runtime = Object.keys(await import(new URL(`${entry}.js`, root)));
    assert.deepEqual(sorted(declaredValues(`${entry}.d.ts`)), sorted(runtime));
  });
}

test('www/embed.d.ts declares the exports of www/embed.js (a custom element: read, not imported)', () => {
  assert.deepEqual(sorted(declaredValues('www/embed.d.ts')), sorted(declaredValues('www/embed.js')));
});
