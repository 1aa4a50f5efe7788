// Run before `npm run bench` and `npm run dance` (plain Node, no dependencies): a fresh
// clone without node_modules gets one line saying what to run, not "tsx: not found".
import { existsSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
if (!existsSync(path.join(root, 'node_modules/.bin/tsx'))) {
  console.error('node_modules is missing (or incomplete): run "npm install" first, then this command again.');
  process.exit(1);
}
