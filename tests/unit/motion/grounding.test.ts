import { describe, expect, test } from 'vitest';
import { contactWeight, footPointIndices, groundFrames, holdStance, JOIN_EASE_FRAMES } from '../../../web/motion/grounding.ts';
import { floorMetrics, lowestFootHeights } from '../../../web/motion/floor-metrics.ts';
import { proceduralDance } from '../../helpers/dance-motion.ts';

// A dancer whose whole body glides at 0.1 m/s while its feet stay in the pose: skating.
const FRAMES = 80;
const GLIDE = [0.1, 0] as const;

function skater() {
  const motion = proceduralDance({ frames: FRAMES, travelMetresPerSecond: [...GLIDE] });
  const J = motion.skeleton.jointNames.length;
  const root = motion.skeleton.parents.indexOf(-1);
  return { motion, J, root, feet: footPointIndices(motion.skeleton) };
}

describe('grounding: the floor is y = 0 and planted feet stay put', () => {
  test('groundFrames puts every frame’s lowest foot point on y = 0 and moves the frame, not the pose', () => {
    const { motion, J, feet } = skater();
    const sunk = motion.positions.slice();
    for (let f = 0; f < FRAMES; f++) for (let j = 0; j < J; j++) sunk[(f * J + j) * 3 + 1] -= 0.004 * f; // drifts down
    const before = sunk.slice();
    const last = groundFrames(sunk, 10, 60, J, feet, false);
    const grounded = { ...motion, positions: sunk };
    const heights = lowestFootHeights(grounded);
    for (let f = 10; f < 70; f++) expect(heights[f]).toBeCloseTo(0, 6);
    expect(heights[5]).toBeLessThan(0); // frames outside the range are left alone
    expect(last).toBeCloseTo(sunk[69 * J * 3 + 1] - before[69 * J * 3 + 1], 5); // the last frame's shift
    for (let f = 10; f < 70; f++) {
      const shift = sunk[f * J * 3 + 1] - before[f * J * 3 + 1];
      for (let j = 0; j < J; j++) {
        expect(sunk[(f * J + j) * 3 + 1] - before[(f * J + j) * 3 + 1]).toBeCloseTo(shift, 5);
        expect(sunk[(f * J + j) * 3]).toBe(before[(f * J + j) * 3]);
      }
    }
    expect(() => footPointIndices({ jointNames: ['spine', 'left_heel'] })).toThrow(/left_toe, right_heel, right_toe/);
  });

  test('at a window join the first frame’s shift is eased in over JOIN_EASE_FRAMES, then every frame stands on y = 0', () => {
    const { motion, J, feet } = skater();
    const p = motion.positions.slice();
    for (let f = 30; f < FRAMES; f++) for (let j = 0; j < J; j++) p[(f * J + j) * 3 + 1] += 0.06; // the new window starts 6 cm up
    const before = p.slice();
    groundFrames(p, 30, 50, J, feet, true);
    const heights = lowestFootHeights({ ...motion, positions: p });
    const own = lowestFootHeights({ ...motion, positions: before });
    const E = JOIN_EASE_FRAMES;
    for (let i = 0; i < E; i++) expect(heights[30 + i]).toBeCloseTo(own[30] * (1 - (i + 1) / (E + 1)), 5);
    for (let f = 30 + E; f < FRAMES; f++) expect(heights[f]).toBeCloseTo(0, 6);
  });

  test('holdStance takes the glide out of planted feet; without contact it leaves the path alone', () => {
    const { motion, J, root, feet } = skater();
    groundFrames(motion.positions, 0, FRAMES, J, feet, false);
    const slideBefore = floorMetrics(motion).contactSlidingMetresPerSecond;
    // The root's own steps, as the trajectory network would give them.
    const p = motion.positions;
    const stepX = (f: number) => p[(f * J + root) * 3] - p[((f - 1) * J + root) * 3];
    const stepZ = (f: number) => p[(f * J + root) * 3 + 2] - p[((f - 1) * J + root) * 3 + 2];
    const held = { ...motion, positions: motion.positions.slice() };
    const [sumX, sumZ] = holdStance(held.positions, 0, FRAMES, J, root, feet, stepX, stepZ, motion.fps);
    const slideAfter = floorMetrics(held).contactSlidingMetresPerSecond;
    console.log(`planted-foot sliding ${slideBefore.toFixed(3)} → ${slideAfter.toFixed(3)} m/s; root held back ${sumX.toFixed(3)} m`);
    expect(slideBefore).toBeGreaterThan(0.08);
    // Not to 0: the pelvis sway moves the two planted feet against each other, and a root
    // translation can only hold their weighted mean.
    expect(slideAfter).toBeLessThan(0.6 * slideBefore);
    expect(sumX).toBeLessThan(0);
    // The correction summed into frame f is what the frame moved by.
    const last = (FRAMES - 1) * J * 3 + root * 3;
    expect(held.positions[last] - motion.positions[last]).toBeCloseTo(sumX, 5);

    const flying = { ...motion, positions: motion.positions.slice() };
    for (let f = 0; f < FRAMES; f++) for (let j = 0; j < J; j++) flying.positions[(f * J + j) * 3 + 1] += 0.5;
    const free = flying.positions.slice();
    expect(holdStance(free, 0, FRAMES, J, root, feet, stepX, stepZ, motion.fps)).toEqual([0, 0]);
    expect(free).toEqual(flying.positions);
  });

  test('contact weight: 1 when low and slow, 0 from 3 cm or 0.3 m/s, continuous between', () => {
    expect(contactWeight(0, 0)).toBe(1);
    expect(contactWeight(0.015, 0.15)).toBe(1);
    expect(contactWeight(0.0225, 0)).toBeCloseTo(0.5, 9);
    expect(contactWeight(0, 0.225)).toBeCloseTo(0.5, 9);
    expect(contactWeight(0.03, 0)).toBe(0);
    expect(contactWeight(0, 0.3)).toBe(0);
    for (let h = 0; h < 0.04; h += 0.001) expect(Math.abs(contactWeight(h + 0.001, 0.1) - contactWeight(h, 0.1))).toBeLessThan(0.07);
  });
});
