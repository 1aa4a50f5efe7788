// The Python side of the benchmarks (librosa, the onnxruntime reference) runs in the
// project's virtual environment, which a fresh clone does not have until it is set up.
import { existsSync } from 'node:fs';
import path from 'node:path';
import { repoRoot } from '../tests/helpers/browser.ts';

/** The venv's python, or an error that says what to run first. */
export function venvPython(root: string = repoRoot): string {
  const python = path.join(root, '.venv/bin/python');
  if (!existsSync(python)) {
    throw new Error(
      `${python} is missing: the Python reference benchmarks run in the project's virtual environment. ` +
        'Run "bash scripts/setup.sh python" first (once, a few minutes; "npm test" does it too), ' +
        'or leave them out: "npm run bench -- --filter journey" needs no Python.',
    );
  }
  return python;
}
