// A dance whose trajectories run elsewhere (RemoteTrajectory: the browser's trajectory
// worker, traj.worker.ts) while the engine runs the next window's poses is the dance the
// engine makes alone, bit for bit: here the remote is a second onnxruntime session of the
// same graph, answering late, ready only from the fourth window on, and failing once.
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, test } from 'vitest';
import { analyzeSamples } from '../../../web/audio/analyze.ts';
import { GenerationEngine, type RemoteTrajectory } from '../../../web/generation/engine.ts';
import { loadModelSet } from '../../../web/generation/model-store.ts';
import { folderModelSource } from '../../../web/generation/node-source.ts';
import { openWasmSession } from '../../../web/generation/onnx.ts';
import { longSong, renderSong } from '../../../scripts/songs/index.ts';
import { repoRoot } from '../../helpers/browser.ts';

const models = path.join(repoRoot, 'public/models');

describe('trajectories run elsewhere', () => {
  test('the same dance as the engine alone, whether the remote is ready, late or failing', async () => {
    const song = renderSong(longSong(40, { sampleRateHz: 22_050 }));
    const analysis = await analyzeSamples(song.channels, 22_050);
    const engine = await GenerationEngine.create(await loadModelSet(folderModelSource(models)));
    const alone = await engine.generate(analysis, { seed: 3 });

    const session = await openWasmSession('traj', new Uint8Array(readFileSync(path.join(models, 'traj.onnx'))));
    const dims = [1, engine.spec.windowFrames, engine.spec.boneChildren.length, 3];
    let calls = 0;
    let windows = 0;
    const remote: RemoteTrajectory = {
      get ready() {
        return windows >= 3;
      },
      async run(poses) {
        calls++;
        // Late, so that the engine's next window is under way meanwhile; the fifth call fails.
        await new Promise((resolve) => setTimeout(resolve, 5));
        if (calls === 5) throw new Error('lost');
        const { root_disp: rootDisp } = await session.run({ poses: { data: poses, dims } });
        return { rootDisp, ms: 1 };
      },
    };
    const motion = engine.createMotion(analysis);
    for await (const w of engine.windows(analysis, motion, { seed: 3, trajectory: remote })) {
      windows = w.index + 1;
      expect(motion.frameCount).toBe(w.startFrame + w.frameCount);
    }
    expect(calls).toBeGreaterThan(3);
    expect(motion.complete).toBe(true);
    expect(motion.frameCount).toBe(alone.frameCount);
    expect(Buffer.from(motion.positions.buffer).equals(Buffer.from(alone.positions.buffer))).toBe(true);
    await session.dispose();
    await engine.dispose();
  }, 120_000);
});
