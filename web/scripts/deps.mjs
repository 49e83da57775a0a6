// Run before `npm run build`: installs the packages from the lock file when they are
// missing, so that one command builds the page on a fresh clone.
import { execSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';

const web = fileURLToPath(new URL('..', import.meta.url));
if (!existsSync(`${web}node_modules/esbuild`)) {
  execSync('npm ci --no-audit --no-fund', { cwd: web, stdio: 'inherit' });
}
