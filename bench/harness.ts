// The benchmark harness behind `npm run bench`. A benchmark file is `bench/<area>.bench.ts`
// exporting `cases: BenchCase[]`; bench/run.ts finds every such file, so adding a file is
// all a later issue does. Each case runs `warmup` untimed times, then `iterations` timed
// ones; the table shows median, min and max, and, when a case names a `baseline` case
// measured in the same run, the ratio of their median times.

import os from 'node:os';

/**
 * How a case's figures are shown. Times: `ms`, `s`. Rates, from the time and the case's
 * own size: `x-realtime` (mediaSeconds per run ÷ seconds taken), `items/s` (itemsPerRun ÷ s).
 */
export type BenchUnit = 'ms' | 's' | 'x-realtime' | 'items/s';

export interface BenchCase<State = unknown> {
  name: string;
  /** Runs once before the warm-up; its result is handed to run and teardown (untimed). */
  setup?: () => State | Promise<State>;
  run: (state: State) => unknown;
  /** Runs before every run, warm-up ones too, untimed: what a person does before the timed step. */
  prepare?: (state: State) => unknown;
  teardown?: (state: State) => void | Promise<void>;
  unit: BenchUnit;
  /** Timed runs (the median of these is the figure). */
  iterations: number;
  /** Untimed runs first (JIT, caches); default 1. */
  warmup?: number;
  /** Name of a case in the same file whose median time this one's is divided by. */
  baseline?: string;
  /** Seconds of audio one run processes; required for `x-realtime`. */
  mediaSeconds?: number;
  /** Items one run processes; required for `items/s`. */
  itemsPerRun?: number;
  /**
   * The run resolves with the milliseconds it measured itself (e.g. between performance
   * marks inside a browser), which are recorded instead of the harness's own clock.
   */
  reportsMs?: boolean;
}

/** Declares a case with its state type checked between setup, run and teardown. */
export function benchCase<State>(c: BenchCase<State>): BenchCase {
  return c as unknown as BenchCase;
}

export interface CaseResult {
  file: string;
  name: string;
  unit: BenchUnit;
  iterations: number;
  warmup: number;
  timesMs: number[];
  medianMs: number;
  minMs: number;
  maxMs: number;
  /** The figures in `unit`: median, and the best and worst run (for rates, best = highest). */
  median: number;
  best: number;
  worst: number;
  baseline?: string;
  /** medianMs ÷ the baseline's medianMs: below 1 is faster than the baseline. */
  timeRatio?: number;
}

export interface MachineDescription {
  cpuModel: string;
  cores: number;
  memoryGiB: number;
  os: string;
  node: string;
  loadAverage1m: number;
  date: string;
}

export interface RunOptions {
  /** Milliseconds from some origin; tests drive it, the CLI uses performance.now. */
  now?: () => number;
  log?: (line: string) => void;
}

export function median(values: readonly number[]): number {
  if (values.length === 0) throw new Error('median of no values');
  const sorted = [...values].sort((a, b) => a - b);
  const middle = sorted.length >> 1;
  return sorted.length % 2 ? sorted[middle] : (sorted[middle - 1] + sorted[middle]) / 2;
}

function checkCase(c: BenchCase, file: string, names: ReadonlySet<string>): void {
  const where = `${file}: case "${c.name}"`;
  if (!Number.isInteger(c.iterations) || c.iterations < 1) throw new Error(`${where}: iterations must be an integer ≥ 1, got ${c.iterations}`);
  if (c.warmup !== undefined && (!Number.isInteger(c.warmup) || c.warmup < 0)) {
    throw new Error(`${where}: warmup must be an integer ≥ 0, got ${c.warmup}`);
  }
  if (c.unit === 'x-realtime' && !(c.mediaSeconds !== undefined && c.mediaSeconds > 0)) {
    throw new Error(`${where}: unit x-realtime needs mediaSeconds (> 0), the audio one run processes`);
  }
  if (c.unit === 'items/s' && !(c.itemsPerRun !== undefined && c.itemsPerRun > 0)) {
    throw new Error(`${where}: unit items/s needs itemsPerRun (> 0)`);
  }
  if (!['ms', 's', 'x-realtime', 'items/s'].includes(c.unit)) {
    throw new Error(`${where}: unit must be one of ms, s, x-realtime, items/s; got ${String(c.unit)}`);
  }
  if (c.baseline !== undefined && !names.has(c.baseline)) {
    throw new Error(`${where}: baseline "${c.baseline}" is not a case of this file; choose one of ${[...names].join(', ')}`);
  }
}

function isThenable(value: unknown): value is PromiseLike<unknown> {
  return typeof value === 'object' && value !== null && typeof (value as PromiseLike<unknown>).then === 'function';
}

async function settle(value: unknown): Promise<void> {
  if (isThenable(value)) await value;
}

/** A run's time in the case's unit. */
function figure(c: BenchCase, ms: number): number {
  switch (c.unit) {
    case 'ms':
      return ms;
    case 's':
      return ms / 1000;
    case 'x-realtime':
      return (c.mediaSeconds ?? 0) / (ms / 1000);
    case 'items/s':
      return (c.itemsPerRun ?? 0) / (ms / 1000);
  }
}

/**
 * Runs the cases of one file in order. A baseline outside the filter is still run (so a
 * ratio is always measured in the same run), but only once it is needed.
 */
export async function runCases(
  file: string,
  cases: readonly BenchCase[],
  selected: (c: BenchCase) => boolean,
  options: RunOptions = {},
): Promise<CaseResult[]> {
  const now = options.now ?? (() => performance.now());
  const log = options.log ?? (() => undefined);
  const names = new Set(cases.map((c) => c.name));
  if (names.size !== cases.length) throw new Error(`${file}: two cases share a name; names must be unique in a file`);
  for (const c of cases) checkCase(c, file, names);
  const wanted = new Set(cases.filter(selected).map((c) => c.name));
  for (const c of cases) if (wanted.has(c.name) && c.baseline) wanted.add(c.baseline);
  const results = new Map<string, CaseResult>();
  for (const c of cases) {
    if (!wanted.has(c.name)) continue;
    log(`${file} › ${c.name}: ${c.warmup ?? 1} warm-up + ${c.iterations} runs`);
    const state = c.setup ? await c.setup() : undefined;
    const timesMs: number[] = [];
    try {
      for (let i = 0; i < (c.warmup ?? 1); i++) {
        if (c.prepare) await settle(c.prepare(state));
        await settle(c.run(state));
      }
      for (let i = 0; i < c.iterations; i++) {
        if (c.prepare) await settle(c.prepare(state));
        const started = now();
        let outcome = c.run(state);
        // Awaiting only real promises keeps sub-millisecond cases free of a microtask hop.
        if (isThenable(outcome)) outcome = await outcome;
        const elapsedMs = now() - started;
        if (c.reportsMs) {
          if (typeof outcome !== 'number' || !Number.isFinite(outcome) || outcome < 0) {
            throw new Error(`${file}: case "${c.name}" reports its own time but run ${i + 1} returned ${String(outcome)}, not milliseconds ≥ 0`);
          }
          timesMs.push(outcome);
        } else timesMs.push(elapsedMs);
      }
    } finally {
      if (c.teardown) await c.teardown(state);
    }
    const medianMs = median(timesMs);
    const minMs = Math.min(...timesMs);
    const maxMs = Math.max(...timesMs);
    results.set(c.name, {
      file,
      name: c.name,
      unit: c.unit,
      iterations: c.iterations,
      warmup: c.warmup ?? 1,
      timesMs,
      medianMs,
      minMs,
      maxMs,
      median: figure(c, medianMs),
      best: figure(c, minMs),
      worst: figure(c, maxMs),
      ...(c.baseline ? { baseline: c.baseline } : {}),
    });
  }
  for (const result of results.values()) {
    const base = result.baseline ? results.get(result.baseline) : undefined;
    if (base) result.timeRatio = result.medianMs / base.medianMs;
  }
  return cases.filter((c) => results.has(c.name)).map((c) => results.get(c.name)!);
}

function formatNumber(value: number): string {
  if (!Number.isFinite(value)) return String(value);
  const magnitude = Math.abs(value);
  if (magnitude >= 100) return value.toFixed(0);
  if (magnitude >= 10) return value.toFixed(1);
  if (magnitude >= 1 || magnitude === 0) return value.toFixed(2);
  return value.toPrecision(3); // per-frame cases: 0.0123 ms stays readable
}

/** The results as an aligned text table (one row per case). */
export function formatTable(results: readonly CaseResult[]): string {
  const header = ['benchmark', 'unit', 'median', 'best', 'worst', 'runs', 'vs baseline'];
  const rows = results.map((r) => [
    `${r.file} › ${r.name}`,
    r.unit,
    formatNumber(r.median),
    formatNumber(r.best),
    formatNumber(r.worst),
    String(r.iterations),
    r.timeRatio !== undefined ? `${formatNumber(r.timeRatio)}× the time of ${r.baseline}` : '',
  ]);
  const widths = header.map((h, i) => Math.max(h.length, ...rows.map((row) => row[i].length)));
  const line = (cells: string[]): string => cells.map((cell, i) => (i === 0 || i === 6 ? cell.padEnd(widths[i]) : cell.padStart(widths[i]))).join('  ').trimEnd();
  return [line(header), line(widths.map((w) => '-'.repeat(w))), ...rows.map(line)].join('\n');
}

export function describeMachine(date = new Date()): MachineDescription {
  const cpus = os.cpus();
  return {
    cpuModel: cpus[0]?.model.trim() ?? 'unknown',
    cores: cpus.length,
    memoryGiB: Math.round((os.totalmem() / 2 ** 30) * 10) / 10,
    os: `${os.type()} ${os.release()} ${os.arch()}`,
    node: process.version,
    loadAverage1m: Math.round(os.loadavg()[0] * 100) / 100,
    date: date.toISOString(),
  };
}
