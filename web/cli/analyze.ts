// npm run analyze -- <audio file> [--json]
// Prints duration, tempo and beat count; with --json, one JSON object on stdout.
import { analyzeFile } from '../audio/analyze-file.ts';
import { isAudioAnalysisError } from '../audio/errors.ts';

const USAGE = 'usage: npm run analyze -- <audio file> [--json]';

async function main(argv: string[]): Promise<number> {
  const json = argv.includes('--json');
  const files = argv.filter((a) => a !== '--json');
  if (files.length !== 1 || files[0].startsWith('--')) {
    process.stderr.write(`${USAGE}\n`);
    return 2;
  }
  try {
    const result = await analyzeFile(files[0]);
    if (json) {
      process.stdout.write(
        `${JSON.stringify({
          file: files[0],
          duration: result.durationSeconds,
          tempo: result.tempoBpm,
          tempoSegments: result.tempoSegments,
          beats: Array.from(result.beatTimesSeconds),
          analysisFrames: result.analysisFrames,
          motionFrames: result.motionFrames,
          warnings: result.warnings,
        })}\n`,
      );
    } else {
      process.stdout.write(`duration ${result.durationSeconds.toFixed(2)} s\n`);
      process.stdout.write(`tempo    ${result.tempoBpm.toFixed(1)} BPM\n`);
      if (result.tempoSegments.length > 1) {
        for (const s of result.tempoSegments) process.stdout.write(`  from ${s.startSeconds.toFixed(1)} s: ${s.bpm.toFixed(1)} BPM\n`);
      }
      process.stdout.write(`beats    ${result.beatTimesSeconds.length}\n`);
      for (const w of result.warnings) process.stdout.write(`note: ${w}\n`);
    }
    return 0;
  } catch (error) {
    if (isAudioAnalysisError(error)) {
      process.stderr.write(`error: ${error.userMessage}\n`);
      return 1;
    }
    throw error;
  }
}

// A reader that stops early (`| head`) is not an error.
process.stdout.on('error', (error: NodeJS.ErrnoException) => {
  if (error.code === 'EPIPE') process.exit(0);
  throw error;
});
process.exitCode = await main(process.argv.slice(2));
