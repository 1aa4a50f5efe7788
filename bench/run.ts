// `npm run bench [-- --filter <substring>] [--out <file>] [--dir <folder>]`: runs every
// bench/*.bench.ts, prints the table of medians and writes bench/results.json with the
// machine's description. The filter matches "<file> › <case>" (file without .bench.ts),
// case-insensitively. --dir points at another folder of bench files (the harness's test).

import { readdirSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { parseArgs } from 'node:util';
import { describeMachine, formatTable, runCases, type BenchCase, type CaseResult } from './harness.ts';

const benchDir = path.dirname(fileURLToPath(import.meta.url));

function isBenchCaseList(value: unknown): value is BenchCase[] {
  return (
    Array.isArray(value) &&
    value.every((c: unknown) => typeof c === 'object' && c !== null && typeof (c as BenchCase).name === 'string' && typeof (c as BenchCase).run === 'function')
  );
}

async function main(): Promise<void> {
  const { values } = parseArgs({
    options: {
      filter: { type: 'string' },
      out: { type: 'string', default: path.join(benchDir, 'results.json') },
      dir: { type: 'string', default: benchDir },
    },
  });
  const dir = path.resolve(values.dir ?? benchDir);
  const filter = values.filter?.toLowerCase();
  const files = readdirSync(dir)
    .filter((f) => f.endsWith('.bench.ts'))
    .sort();
  if (files.length === 0) throw new Error(`no benchmark files (*.bench.ts) in ${dir}`);
  const machine = describeMachine();
  console.log(`${machine.cpuModel}, ${machine.cores} cores, ${machine.memoryGiB} GiB, ${machine.os}, Node ${machine.node}, load ${machine.loadAverage1m}`);
  const results: CaseResult[] = [];
  const notes: Record<string, unknown> = {};
  for (const file of files) {
    const label = file.replace(/\.bench\.ts$/, '');
    const module: unknown = await import(pathToFileURL(path.join(dir, file)).href);
    const cases = (module as { cases?: unknown }).cases;
    if (!isBenchCaseList(cases)) throw new Error(`${path.join(dir, file)} must export "cases": an array of { name, run, unit, iterations, ... }`);
    const selected = (c: BenchCase): boolean => !filter || `${label} › ${c.name}`.toLowerCase().includes(filter);
    if (!cases.some(selected)) continue;
    results.push(...(await runCases(label, cases, selected, { log: (line) => console.log(line) })));
    // A file may say what its figures depend on (e.g. whether WebGL ran in software).
    const describe = (module as { notes?: unknown }).notes;
    if (typeof describe === 'function') {
      notes[label] = await (describe as () => unknown)();
      console.log(`${label}: ${JSON.stringify(notes[label])}`);
    }
  }
  if (results.length === 0) {
    throw new Error(`--filter "${values.filter}" matches no benchmark; names look like "songs › synthesize 3-min song"`);
  }
  console.log(`\n${formatTable(results)}\n`);
  const out = values.out ?? path.join(benchDir, 'results.json');
  writeFileSync(out, `${JSON.stringify({ machine, filter: values.filter ?? null, notes, results }, null, 2)}\n`);
  console.log(`wrote ${path.relative(process.cwd(), out)}`);
}

main().catch((error: unknown) => {
  console.error(error instanceof Error ? error.message : error);
  process.exit(1);
});
