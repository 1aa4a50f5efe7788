// Per display frame cost of putting the dance on the default character: sampling the
// 10 fps motion, retargeting, foot lock, and the skeleton's bone matrices. Goal < 0.5 ms.
import type { SkinnedMesh } from 'three';
import { benchCase } from './harness.ts';
import { CharacterAnimator } from '../web/character/animator.ts';
import { createDefaultCharacter } from '../web/character/default-character.ts';
import { Retargeter, motionLegLength } from '../web/character/retarget.ts';
import { MotionSampler } from '../web/motion/interpolate.ts';
import { proceduralDance } from '../tests/helpers/dance-motion.ts';

const FRAME_SECONDS = 1 / 60;
const motion = proceduralDance({ frames: 600, travelMetresPerSecond: [0.05, 0.02] });

function bodyOf(character: ReturnType<typeof createDefaultCharacter>): SkinnedMesh {
  let body: SkinnedMesh | null = null;
  character.object.traverse((o) => { if ((o as SkinnedMesh).isSkinnedMesh) body = o as SkinnedMesh; });
  if (!body) throw new Error('default character without a skinned mesh');
  return body;
}

interface State { animator: CharacterAnimator; body: SkinnedMesh; t: number }

function animatorState(footLock: boolean): State {
  const character = createDefaultCharacter(motion.skeleton);
  return { animator: new CharacterAnimator(character, motion, { footLock }), body: bodyOf(character), t: 0 };
}

/** One display frame: the next song time, posed, and the bone matrices the GPU gets. */
function frame(state: State): void {
  state.t = (state.t + FRAME_SECONDS) % (motion.durationSeconds - 0.2);
  state.animator.update(state.t);
  state.body.skeleton.update();
}

export const cases = [
  benchCase({
    name: 'default character: sample + retarget + foot lock + skeleton update (one frame)',
    unit: 'ms', iterations: 3000, warmup: 300,
    setup: () => animatorState(true), run: frame,
  }),
  benchCase({
    name: 'default character: sample + retarget + skeleton update, no foot lock (one frame)',
    unit: 'ms', iterations: 3000, warmup: 300,
    setup: () => animatorState(false), run: frame,
  }),
  benchCase({
    name: 'default character: retarget + skeleton update only (one frame)',
    unit: 'ms', iterations: 3000, warmup: 300,
    setup: () => {
      const character = createDefaultCharacter(motion.skeleton);
      const stride = motion.skeleton.jointNames.length * 3;
      const pose = motion.positions.subarray(0, stride);
      return { retargeter: new Retargeter(character.rig, motion.skeleton, motionLegLength(motion.skeleton, pose)), body: bodyOf(character), stride, k: 0 };
    },
    run: (s: { retargeter: Retargeter; body: SkinnedMesh; stride: number; k: number }) => {
      s.k = (s.k + 1) % motion.frameCount;
      s.retargeter.apply(motion.positions.subarray(s.k * s.stride, (s.k + 1) * s.stride));
      s.body.skeleton.update();
    },
  }),
  benchCase({
    name: 'motion sampling only (Catmull-Rom + bone lengths, one frame)',
    unit: 'ms', iterations: 3000, warmup: 300,
    setup: () => ({ sampler: new MotionSampler(motion.skeleton), out: new Float32Array(motion.skeleton.jointNames.length * 3), t: 0 }),
    run: (s: { sampler: MotionSampler; out: Float32Array; t: number }) => {
      s.t = (s.t + FRAME_SECONDS) % motion.durationSeconds;
      s.sampler.sample(motion, s.t, s.out);
    },
  }),
];
