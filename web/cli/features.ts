// npm run features -- <audio file> --out <dir>
// npm run features -- --batch <list file>      (lines "audio<TAB>outdir"; one Node start-up for many songs)
// Writes the feature files of docs/ARCHITECTURE.md. In batch mode a bad song is reported
// on stderr and skipped; the exit status is 1 if any song failed.
import { readFile } from 'node:fs/promises';
import { analyzeFile, writeFeatureFiles } from '../audio/analyze-file.ts';
import { isAudioAnalysisError } from '../audio/errors.ts';

const USAGE = 'usage: npm run features -- <audio file> --out <dir>\n       npm run features -- --batch <list file>   (one "audio<TAB>outdir" per line)';

function option(argv: string[], name: string): string | undefined {
  const i = argv.indexOf(name);
  return i >= 0 ? argv[i + 1] : undefined;
}

async function one(audio: string, outDir: string): Promise<boolean> {
  try {
    const result = await analyzeFile(audio);
    await writeFeatureFiles(result, outDir);
    process.stderr.write(`${audio}: ${result.durationSeconds.toFixed(1)} s, ${result.tempoBpm.toFixed(1)} BPM, ${result.beatTimesSeconds.length} beats -> ${outDir}\n`);
    return true;
  } catch (error) {
    if (isAudioAnalysisError(error)) {
      process.stderr.write(`error: ${audio}: ${error.userMessage}\n`);
      return false;
    }
    throw error;
  }
}

async function main(argv: string[]): Promise<number> {
  const batch = option(argv, '--batch');
  if (batch !== undefined) {
    const lines = (await readFile(batch, 'utf8')).split(/\r?\n/).filter((l) => l.trim() !== '' && !l.startsWith('#'));
    let failed = 0;
    for (const [n, line] of lines.entries()) {
      const parts = line.split('\t');
      if (parts.length !== 2 || !parts[0] || !parts[1]) {
        process.stderr.write(`error: ${batch}:${n + 1}: expected "audio<TAB>outdir", got ${JSON.stringify(line)}\n`);
        failed++;
        continue;
      }
      if (!(await one(parts[0], parts[1]))) failed++;
    }
    process.stderr.write(`${lines.length - failed}/${lines.length} songs done\n`);
    return failed > 0 ? 1 : 0;
  }
  const out = option(argv, '--out');
  const files = argv.filter((a, i) => !a.startsWith('--') && argv[i - 1] !== '--out');
  if (!out || files.length !== 1) {
    process.stderr.write(`${USAGE}\n`);
    return 2;
  }
  return (await one(files[0], out)) ? 0 : 1;
}

process.exitCode = await main(process.argv.slice(2));
