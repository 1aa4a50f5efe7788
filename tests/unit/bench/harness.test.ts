import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { describe, expect, test } from 'vitest';
import { benchCase, describeMachine, formatTable, median, runCases, type BenchCase } from '../../../bench/harness.ts';

const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../..');

/** A clock the cases advance themselves: run i of a case "takes" durations[i] ms. */
function scriptedCase(name: string, durationsMs: number[], clock: { t: number }, extra: Partial<BenchCase> = {}): BenchCase & { calls: string[] } {
  const calls: string[] = [];
  let run = 0;
  return {
    name,
    unit: 'ms',
    iterations: durationsMs.length - (extra.warmup ?? 1),
    calls,
    setup: () => {
      calls.push('setup');
      return 'state';
    },
    run: (state: unknown) => {
      calls.push(`run:${String(state)}`);
      clock.t += durationsMs[run++];
    },
    teardown: () => {
      calls.push('teardown');
    },
    ...extra,
  };
}

describe('bench harness', () => {
  test('median of odd and even counts', () => {
    expect(median([5, 1, 3])).toBe(3);
    expect(median([4, 1, 3, 2])).toBe(2.5);
    expect(() => median([])).toThrow(/no values/);
  });

  test('warm-up runs are not timed; median, min and max come from the timed runs; lifecycle in order', async () => {
    const clock = { t: 0 };
    const c = scriptedCase('a', [1000, 5, 1, 3], clock);
    const [result] = await runCases('file', [c], () => true, { now: () => clock.t });
    expect(result.timesMs).toEqual([5, 1, 3]);
    expect([result.medianMs, result.minMs, result.maxMs]).toEqual([3, 1, 5]);
    expect(c.calls).toEqual(['setup', 'run:state', 'run:state', 'run:state', 'run:state', 'teardown']);
  });

  test('prepare runs before every run, untimed', async () => {
    const clock = { t: 0 };
    const c = scriptedCase('p', [1000, 5, 1, 3], clock);
    c.prepare = (state: unknown) => {
      c.calls.push(`prepare:${String(state)}`);
      clock.t += 10_000;
    };
    const [result] = await runCases('file', [c], () => true, { now: () => clock.t });
    expect(result.timesMs).toEqual([5, 1, 3]);
    expect(c.calls).toEqual(['setup', ...Array(4).fill(['prepare:state', 'run:state']).flat(), 'teardown']);
  });

  test('rates: x-realtime and items/s from the case size; best is the fastest run', async () => {
    const clock = { t: 0 };
    const now = (): number => clock.t;
    const realtime = scriptedCase('rt', [0, 2000, 1000, 4000], clock, { unit: 'x-realtime', mediaSeconds: 180 });
    const items = scriptedCase('it', [0, 500, 250, 1000], clock, { unit: 'items/s', itemsPerRun: 10 });
    const [rt, it] = await runCases('f', [realtime, items], () => true, { now });
    expect([rt.median, rt.best, rt.worst]).toEqual([90, 180, 45]);
    expect([it.median, it.best, it.worst]).toEqual([20, 40, 10]);
  });

  test('a baseline is run even when filtered out, and the ratio compares median times', async () => {
    const clock = { t: 0 };
    const base = scriptedCase('base', [0, 10, 10, 10], clock);
    const fast = scriptedCase('fast', [0, 5, 5, 5], clock, { baseline: 'base' });
    const other = scriptedCase('other', [0, 1, 1, 1], clock);
    const results = await runCases('f', [base, fast, other], (c) => c.name === 'fast', { now: () => clock.t });
    expect(results.map((r) => r.name)).toEqual(['base', 'fast']);
    expect(results[1].timeRatio).toBe(0.5);
    expect(other.calls).toEqual([]);
    const table = formatTable(results);
    expect(table).toMatch(/f › fast .* 0\.500× the time of base/);
    expect(table.split('\n')).toHaveLength(4);
  });

  test('a case that reports its own time is recorded by what each run returns, not by the clock', async () => {
    const clock = { t: 0 };
    const reported = [7, 250, 40, 90];
    let run = 0;
    const c = benchCase({
      name: 'marks',
      unit: 's',
      iterations: 3,
      reportsMs: true,
      run: async () => {
        clock.t += 1000;
        return reported[run++];
      },
    });
    const [result] = await runCases('f', [c], () => true, { now: () => clock.t });
    expect(result.timesMs).toEqual([250, 40, 90]);
    expect([result.median, result.best, result.worst]).toEqual([0.09, 0.04, 0.25]);
    const broken = benchCase({ name: 'nothing', unit: 'ms', iterations: 1, warmup: 0, reportsMs: true, run: () => undefined });
    await expect(runCases('f', [broken], () => true)).rejects.toThrow(/case "nothing" reports its own time but run 1 returned undefined/);
  });

  test('teardown runs even when a run throws, and the error comes through', async () => {
    const calls: string[] = [];
    const failing = benchCase({
      name: 'boom',
      unit: 'ms',
      iterations: 2,
      warmup: 0,
      setup: () => 1,
      run: () => {
        throw new Error('run failed');
      },
      teardown: () => {
        calls.push('teardown');
      },
    });
    await expect(runCases('f', [failing], () => true)).rejects.toThrow('run failed');
    expect(calls).toEqual(['teardown']);
  });

  test('bad cases are refused with the file, the case and what to give', async () => {
    const run = (): void => undefined;
    await expect(runCases('f', [{ name: 'x', unit: 'ms', iterations: 0, run }], () => true)).rejects.toThrow(/f: case "x": iterations must be/);
    await expect(runCases('f', [{ name: 'x', unit: 'x-realtime', iterations: 1, run }], () => true)).rejects.toThrow(/needs mediaSeconds/);
    await expect(runCases('f', [{ name: 'x', unit: 'ms', iterations: 1, run, baseline: 'y' }], () => true)).rejects.toThrow(/baseline "y" is not a case/);
    await expect(
      runCases('f', [{ name: 'x', unit: 'ms', iterations: 1, run }, { name: 'x', unit: 'ms', iterations: 1, run }], () => true),
    ).rejects.toThrow(/share a name/);
  });

  test('the machine description names CPU, cores, memory, OS, Node and the date', () => {
    const machine = describeMachine(new Date('2026-01-02T03:04:05Z'));
    expect(machine.cores).toBeGreaterThan(0);
    expect(machine.memoryGiB).toBeGreaterThan(0);
    expect(machine.cpuModel.length).toBeGreaterThan(0);
    expect(machine.node).toBe(process.version);
    expect(machine.os).toMatch(/\S+ \S+ \S+/);
    expect(machine.date).toBe('2026-01-02T03:04:05.000Z');
  });
});

describe('npm run bench (bench/run.ts)', () => {
  test('finds the *.bench.ts files of a folder, filters, prints the table and writes results.json', () => {
    const dir = mkdtempSync(path.join(os.tmpdir(), 'bench-'));
    try {
      const loop = (n: number): string => `() => { let x = 0; for (let i = 0; i < ${n}; i++) x += i; return x; }`;
      writeFileSync(
        path.join(dir, 'tiny.bench.ts'),
        `export const cases = [
          { name: 'slow loop', unit: 'ms', iterations: 3, run: ${loop(200000)} },
          { name: 'fast loop', unit: 'items/s', itemsPerRun: 1000, iterations: 3, baseline: 'slow loop', run: ${loop(1000)} },
          { name: 'unrelated', unit: 'ms', iterations: 1, run: () => { throw new Error('must not run'); } },
        ];\n`,
      );
      writeFileSync(path.join(dir, 'other.bench.ts'), `export const cases = [{ name: 'never', unit: 'ms', iterations: 1, run: () => { throw new Error('filtered'); } }];\n`);
      const out = path.join(dir, 'results.json');
      const stdout = execFileSync(process.execPath, ['--import', 'tsx', path.join(repoRoot, 'bench/run.ts'), '--dir', dir, '--filter', 'FAST', '--out', out], {
        cwd: repoRoot,
        encoding: 'utf8',
      });
      expect(stdout).toMatch(/tiny › fast loop +items\/s/);
      expect(stdout).toMatch(/× the time of slow loop/);
      const written = JSON.parse(readFileSync(out, 'utf8')) as {
        machine: { cores: number; node: string; date: string };
        filter: string;
        results: { name: string; timesMs: number[]; timeRatio?: number }[];
      };
      expect(written.filter).toBe('FAST');
      expect(written.machine.node).toBe(process.version);
      expect(written.results.map((r) => r.name)).toEqual(['slow loop', 'fast loop']);
      expect(written.results[1].timesMs).toHaveLength(3);
      // The ratio is the two medians' (which loop is faster is the machine's business: a
      // 5 µs loop preempted once on a loaded machine can take longer than a 200 µs one).
      const [slow, fast] = written.results;
      expect(written.results[1].timeRatio).toBeCloseTo(median(fast.timesMs) / median(slow.timesMs), 10);
    } finally {
      rmSync(dir, { recursive: true, force: true });
    }
  });
});
