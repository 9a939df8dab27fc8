// `npm start`: installs what is missing (scripts/install.mjs: wasm32 target, wasm-pack,
// wasm-bindgen-cli, node_modules), builds pkg/ when the Rust sources changed,
// and serves the demo on http://localhost:8080 (PORT and HOST override).
import { ensure } from './install.mjs';

try {
  ensure({ purpose: 'start' });
} catch (e) {
  console.error(`npm start: ${e.message}`);
  process.exit(1);
}
const { serve } = await import('./serve.mjs');
const { build } = await import('./build.mjs');
try {
  build();
} catch (e) {
  console.error(`npm start: ${e.message}`);
  process.exit(1);
}
await serve({ port: +(process.env.PORT ?? 8080), host: process.env.HOST ?? '127.0.0.1' });
