// Bundles the front end into one folder the server serves: node build.mjs [--out DIR]
import { build } from 'esbuild';
import { copyFileSync, mkdirSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const outIndex = process.argv.indexOf('--out');
const out = resolve(outIndex > 0 ? process.argv[outIndex + 1] : join(here, 'dist'));
mkdirSync(join(out, 'web'), { recursive: true });
const entries = { assistant: 'assistant.js', viewer: 'viewer.js', training: 'training-page.js' };
for (const [page, entry] of Object.entries(entries)) {
  await build({
    entryPoints: [join(here, 'src', entry)],
    bundle: true,
    minify: true,
    format: 'iife',
    target: ['chrome110'],
    outfile: join(out, 'web', `${page}.js`),
    logLevel: 'warning',
  });
}
copyFileSync(join(here, 'src', 'index.html'), join(out, 'index.html'));
copyFileSync(join(here, 'src', 'viewer.html'), join(out, 'viewer.html'));
copyFileSync(join(here, 'src', 'training.html'), join(out, 'training.html'));
copyFileSync(join(here, 'src', 'style.css'), join(out, 'web', 'style.css'));
copyFileSync(join(here, 'src', 'viewer.css'), join(out, 'web', 'viewer.css'));
console.error(`mobimo web: bundled into ${out}`);
