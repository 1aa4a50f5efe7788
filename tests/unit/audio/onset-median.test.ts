import { describe, expect, it } from 'vitest';
import { evenMedian } from '../../../web/audio/onset.ts';

function sortedMedian(values: Float64Array): number {
  const sorted = Float64Array.from(values).sort();
  const half = sorted.length / 2;
  return 0.5 * (sorted[half - 1] + sorted[half]);
}

describe('evenMedian (the onset envelope median over mel bands)', () => {
  it('equals the sort-based median on random, tied, zero-heavy and ordered inputs', () => {
    let seed = 7;
    const random = (): number => {
      seed = (seed * 1103515245 + 12345) % 2147483648;
      return seed / 2147483648;
    };
    const cases: Float64Array[] = [];
    for (let c = 0; c < 400; c++) {
      const n = 2 * (1 + Math.floor(random() * 80));
      const kind = c % 4;
      cases.push(
        Float64Array.from({ length: n }, (_, i) =>
          kind === 0 ? random() : kind === 1 ? (random() < 0.7 ? 0 : random()) : kind === 2 ? Math.floor(random() * 3) : c % 8 < 4 ? i : n - i,
        ),
      );
    }
    for (const values of cases) {
      const expected = sortedMedian(values);
      expect(evenMedian(Float64Array.from(values))).toBe(expected);
    }
  });

  it('handles two values and all-equal values', () => {
    expect(evenMedian(Float64Array.of(3, 1))).toBe(2);
    expect(evenMedian(new Float64Array(128).fill(0.25))).toBe(0.25);
  });
});
