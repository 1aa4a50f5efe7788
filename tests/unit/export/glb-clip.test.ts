// The GLB's animation is sampled from the real default character and retargeter: played
// back with three's AnimationMixer, it must reproduce the pose the app shows at any time.
import { describe, expect, test } from 'vitest';
import { AnimationMixer, Quaternion, Vector3, type Object3D } from 'three';
import { sampleDanceClip } from '../../../web/export/glb.ts';
import { createDefaultCharacter } from '../../../web/character/default-character.ts';
import { Retargeter, motionLegLength } from '../../../web/character/retarget.ts';
import { MotionSampler } from '../../../web/motion/interpolate.ts';
import { proceduralDance } from '../../helpers/dance-motion.ts';

function rigged() {
  const motion = proceduralDance({ frames: 40, fps: 10, tempoBpm: 120, travelMetresPerSecond: [0.1, 0] });
  const character = createDefaultCharacter(motion.skeleton);
  const pose = new Float32Array(motion.skeleton.jointNames.length * 3);
  const sampler = new MotionSampler(motion.skeleton);
  sampler.sample(motion, 0, pose);
  const retargeter = new Retargeter(character.rig, motion.skeleton, motionLegLength(motion.skeleton, pose));
  const poseAt = (t: number): void => {
    sampler.sample(motion, t, pose);
    retargeter.apply(pose);
    character.object.updateMatrixWorld(true);
  };
  return { motion, character, poseAt };
}

function boneState(root: Object3D): Map<string, { q: Quaternion; p: Vector3 }> {
  const state = new Map<string, { q: Quaternion; p: Vector3 }>();
  root.traverse((node) => state.set(node.uuid, { q: node.quaternion.clone(), p: node.position.clone() }));
  return state;
}

describe('GLB dance clip', () => {
  test('played back by AnimationMixer, it gives the retargeted pose at sample times and between them', async () => {
    const { character, poseAt } = rigged();
    const duration = 3.9;
    const clip = await sampleDanceClip({ root: character.object, durationSeconds: duration, sampleFps: 30, poseAt, clipName: 'dance' });
    expect(clip.duration).toBeCloseTo(duration, 6);
    expect(clip.tracks.some((t) => t.name.endsWith('.quaternion'))).toBe(true);
    expect(clip.tracks.some((t) => t.name.endsWith('.position'))).toBe(true); // the hips travel
    // Bones that never move (none of the fingers exist here; the mesh itself) get no track.
    const names = new Set(clip.tracks.map((t) => t.name.split('.')[0]));
    expect(names.has(character.object.name)).toBe(false);

    // Sampling leaves the rig in its rest pose (the GLB's static transforms).
    const restAfter = boneState(character.object);
    const fresh = createDefaultCharacter(rigged().motion.skeleton);
    const restNames = new Map<string, Quaternion>();
    fresh.object.traverse((node) => restNames.set(node.name, node.quaternion.clone()));
    character.object.traverse((node) => {
      const want = restNames.get(node.name);
      if (want) expect(restAfter.get(node.uuid)!.q.angleTo(want)).toBeLessThan(1e-6);
    });

    const mixer = new AnimationMixer(character.object);
    mixer.clipAction(clip).play();
    for (const t of [0, 1 / 30, 1.0, 2.05, 3.5]) {
      poseAt(t);
      const expected = boneState(character.object);
      poseAt(0.5); // move away, then let the mixer put it back
      mixer.setTime(t);
      const actual = boneState(character.object);
      for (const [uuid, want] of expected) {
        const got = actual.get(uuid)!;
        // Off-sample times interpolate between keys 1/30 s apart: within about 1.5 degrees.
        const angle = 2 * Math.acos(Math.min(1, Math.abs(got.q.dot(want.q))));
        expect(angle).toBeLessThan(t * 30 === Math.round(t * 30) ? 1e-3 : 0.03);
        expect(got.p.distanceTo(want.p)).toBeLessThan(0.005);
      }
    }
  });

  test('is cancellable, and a dance without movement is refused with a message', async () => {
    const { character, poseAt } = rigged();
    const controller = new AbortController();
    controller.abort();
    await expect(sampleDanceClip({ root: character.object, durationSeconds: 2, sampleFps: 30, poseAt, clipName: 'x', signal: controller.signal }))
      .rejects.toThrow(/cancelled/);
    await expect(sampleDanceClip({ root: character.object, durationSeconds: 2, sampleFps: 30, poseAt: () => undefined, clipName: 'x' }))
      .rejects.toThrow(/did not move/);
    await expect(sampleDanceClip({ root: character.object, durationSeconds: 0, sampleFps: 30, poseAt, clipName: 'x' }))
      .rejects.toThrow(/positive duration/);
  });
});
