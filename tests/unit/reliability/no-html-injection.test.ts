// No user-controlled string reaches an HTML parser: nothing under web/ (the app, the
// widget, the workers, the dev harness pages) uses the APIs that parse markup from a
// string. Comments may name them (to say they are not used); code may not. The browser
// tests (reliability-csp*.test.ts) check the same end to end with hostile file names
// and widget attributes.
import { mkdtempSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { repoRoot } from '../../helpers/browser.ts';

/** Sinks that turn a string into markup (or script). */
const SINKS = /\.(innerHTML|outerHTML)\s*[+]?=|\binsertAdjacentHTML\s*\(|\bdocument\.(write|writeln)\s*\(|\bcreateContextualFragment\s*\(|\bparseFromString\s*\(|\bsrcdoc\b|\bsetHTMLUnsafe\s*\(|\bnew\s+Function\s*\(|\beval\s*\(/;

function sourceFiles(dir: string): string[] {
  return readdirSync(dir, { withFileTypes: true }).flatMap((entry) => {
    const full = path.join(dir, entry.name);
    if (entry.isDirectory()) return sourceFiles(full);
    return /\.(ts|js|html)$/.test(entry.name) ? [full] : [];
  });
}

/** The code of a file with comments blanked (line numbers kept); strings stay, they may be code for eval. */
function withoutComments(text: string): string {
  return text.replace(/\/\*[\s\S]*?\*\//g, (c) => c.replace(/[^\n]/g, ' ')).replace(/(^|[^:'"`])\/\/.*$/gm, '$1').replace(/<!--[\s\S]*?-->/g, (c) => c.replace(/[^\n]/g, ' '));
}

export function htmlSinks(files: readonly string[]): string[] {
  const found: string[] = [];
  for (const file of files) {
    withoutComments(readFileSync(file, 'utf8')).split('\n').forEach((line, i) => {
      if (SINKS.test(line)) found.push(`${path.relative(repoRoot, file)}:${i + 1}: ${line.trim()}`);
    });
  }
  return found;
}

describe('no HTML injection sinks in web/', () => {
  it('no file under web/ parses markup from a string (innerHTML, outerHTML, insertAdjacentHTML, document.write, …)', () => {
    const files = sourceFiles(path.join(repoRoot, 'web'));
    expect(files.length).toBeGreaterThan(50);
    expect(htmlSinks(files)).toEqual([]);
  });

  it('the scan finds each sink when it is there (so the test above can fail)', () => {
    const samples = [
      'el.innerHTML = name;',
      'el.outerHTML += name;',
      "el.insertAdjacentHTML('beforeend', name);",
      'document.write(name);',
      'range.createContextualFragment(name);',
      "new DOMParser().parseFromString(name, 'text/html');",
      "frame.srcdoc = name;",
      'eval(name);',
    ];
    const dir = mkdtempSync(path.join(tmpdir(), 'html-sinks-'));
    const file = path.join(dir, 'sample.ts');
    try {
      writeFileSync(file, `${samples.join('\n')}\n// el.innerHTML = ok, a comment\n`);
      expect(htmlSinks([file])).toHaveLength(samples.length);
    } finally {
      rmSync(dir, { recursive: true, force: true });
    }
  });
});
