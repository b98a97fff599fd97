// Bundles the front end into one folder the server serves: node build.mjs [--out DIR]
import { build } from 'esbuild';
import { copyFileSync, mkdirSync, readdirSync, rmSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const outIndex = process.argv.indexOf('--out');
const out = resolve(outIndex > 0 ? process.argv[outIndex + 1] : join(here, 'dist'));
mkdirSync(join(out, 'web'), { recursive: true });
// chunks of earlier builds have other hashes: start clean
for (const f of readdirSync(join(out, 'web'))) if (/^chunk-.*\.js$/.test(f)) rmSync(join(out, 'web', f));
// One ES-module build of the three pages with code splitting: three.js and urdf-loader land in
// a shared chunk that the assistant screen loads after its menu is up (a dynamic import), the
// viewer at once.
await build({
  entryPoints: { assistant: join(here, 'src', 'assistant.js'), viewer: join(here, 'src', 'viewer.js'),
    training: join(here, 'src', 'training-page.js') },
  bundle: true,
  splitting: true,
  minify: true,
  format: 'esm',
  target: ['chrome110'],
  outdir: join(out, 'web'),
  entryNames: '[name]',
  chunkNames: 'chunk-[hash]',
  metafile: false,
  logLevel: 'warning',
});
copyFileSync(join(here, 'src', 'index.html'), join(out, 'index.html'));
copyFileSync(join(here, 'src', 'viewer.html'), join(out, 'viewer.html'));
copyFileSync(join(here, 'src', 'training.html'), join(out, 'training.html'));
copyFileSync(join(here, 'src', 'style.css'), join(out, 'web', 'style.css'));
copyFileSync(join(here, 'src', 'viewer.css'), join(out, 'web', 'viewer.css'));
console.error(`mobimo web: bundled into ${out}`);
