// `npm run build`: the WebAssembly module (cargo, release) and the page (esbuild) into
// dist/, a static folder for any static host. The shipped scenarios are bundled as the
// examples menu, so the page needs nothing but its own files.
import { execFileSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { copyFileSync, mkdirSync, readdirSync, readFileSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import * as esbuild from 'esbuild';

const web = join(dirname(fileURLToPath(import.meta.url)), '..');
const dist = join(web, 'dist');
const scenarios = join(web, '..', 'scenarios');

execFileSync(
  'cargo',
  ['build', '--release', '--locked', '--target', 'wasm32-unknown-unknown', '--manifest-path', join(web, 'wasm', 'Cargo.toml')],
  { stdio: 'inherit' },
);
rmSync(dist, { recursive: true, force: true });
mkdirSync(dist, { recursive: true });
const wasm = join(web, 'wasm', 'target', 'wasm32-unknown-unknown', 'release', 'rlscript_wasm.wasm');
copyFileSync(wasm, join(dist, 'rlscript.wasm'));

/** `import examples from 'examples'`: [{name, file, text}] of every shipped scenario. */
const examples = {
  name: 'examples',
  setup(build) {
    build.onResolve({ filter: /^examples$/ }, () => ({ path: 'examples', namespace: 'examples' }));
    build.onLoad({ filter: /.*/, namespace: 'examples' }, () => {
      const files = readdirSync(scenarios).filter((f) => f.endsWith('.rlgrid')).sort();
      const list = files.map((file) => ({
        name: file.replace(/\.rlgrid$/, '').replaceAll('_', ' '),
        file,
        text: readFileSync(join(scenarios, file), 'utf8'),
      }));
      return { contents: `export default ${JSON.stringify(list)};`, loader: 'js', watchFiles: files.map((f) => join(scenarios, f)) };
    });
  },
};

await esbuild.build({
  entryPoints: { main: join(web, 'src', 'main.js'), worker: join(web, 'src', 'worker.js') },
  bundle: true,
  format: 'esm',
  minify: true,
  sourcemap: false,
  outdir: dist,
  plugins: [examples],
  logLevel: 'warning',
});
for (const file of ['index.html', 'style.css']) copyFileSync(join(web, 'src', file), join(dist, file));
// The service worker's cache is named after the files it caches.
const hash = createHash('sha256');
for (const file of readdirSync(dist).sort()) hash.update(file).update(readFileSync(join(dist, file)));
const sw = readFileSync(join(web, 'src', 'sw.js'), 'utf8').replace('__BUILD__', hash.digest('hex').slice(0, 16));
writeFileSync(join(dist, 'sw.js'), sw);

const size = statSync(join(dist, 'rlscript.wasm')).size;
const total = readdirSync(dist).reduce((n, f) => n + statSync(join(dist, f)).size, 0);
console.log(`built dist/: rlscript.wasm ${(size / 1e6).toFixed(2)} MB, ${(total / 1e6).toFixed(2)} MB in all`);
