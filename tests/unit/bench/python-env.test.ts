import { mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { expect, test } from 'vitest';
import { venvPython } from '../../../bench/python-env.ts';

test('without .venv the Python benchmarks say what to run first; with it they get its python', () => {
  const root = mkdtempSync(path.join(os.tmpdir(), 'bench-venv-'));
  try {
    expect(() => venvPython(root)).toThrow(/\.venv\/bin\/python is missing.*Run "bash scripts\/setup\.sh python" first.*--filter journey/);
    mkdirSync(path.join(root, '.venv/bin'), { recursive: true });
    writeFileSync(path.join(root, '.venv/bin/python'), '');
    expect(venvPython(root)).toBe(path.join(root, '.venv/bin/python'));
  } finally {
    rmSync(root, { recursive: true, force: true });
  }
});
