// The shipped code (dependencies, not devDependencies) has no known high or critical
// vulnerability: `npm audit --omit=dev --json` asks the registry's advisory database.
// Without a registry (offline machine) the test is skipped and says why.
import { execFile } from 'node:child_process';
import { promisify } from 'node:util';
import { describe, expect, it } from 'vitest';
import { repoRoot } from '../../helpers/browser.ts';

interface AuditReport {
  metadata?: { vulnerabilities?: Record<string, number>; dependencies?: { prod?: number } };
  vulnerabilities?: Record<string, { severity: string; via: unknown[] }>;
  error?: { code?: string; summary?: string };
}

async function audit(): Promise<{ report: AuditReport | null; problem: string | null }> {
  try {
    const { stdout } = await promisify(execFile)('npm', ['audit', '--omit=dev', '--json'], { cwd: repoRoot, timeout: 60_000, maxBuffer: 32 * 1024 * 1024 });
    return { report: JSON.parse(stdout) as AuditReport, problem: null };
  } catch (error) {
    // npm audit exits 1 when it finds anything: the report is still on stdout.
    const stdout = (error as { stdout?: string }).stdout ?? '';
    try {
      const report = JSON.parse(stdout) as AuditReport;
      if (report.error) return { report: null, problem: `${report.error.code ?? ''} ${report.error.summary ?? ''}`.trim() };
      return { report, problem: null };
    } catch {
      return { report: null, problem: error instanceof Error ? error.message.split('\n')[0] : String(error) };
    }
  }
}

const result = await audit();
if (result.problem) console.warn(`npm audit skipped: the registry could not be asked (${result.problem}). Run "npm audit --omit=dev" where the registry is reachable.`);

describe('npm audit of the shipped dependencies', () => {
  it.skipIf(result.report === null)(`has no high or critical findings${result.problem ? ` (skipped: the registry could not be asked: ${result.problem})` : ''}`, () => {
    const report = result.report!;
    const counts = report.metadata?.vulnerabilities ?? {};
    const serious = Object.entries(report.vulnerabilities ?? {}).filter(([, v]) => v.severity === 'high' || v.severity === 'critical').map(([name, v]) => `${name} (${v.severity})`);
    expect(serious).toEqual([]);
    expect((counts.high ?? 0) + (counts.critical ?? 0)).toBe(0);
  });
});
