// Beat-tracking scores as mir_eval defines them (F-measure with a ±window match, each
// reference beat matched at most once), for the beat tests and the librosa comparison.

/** F-measure of `estimated` against `reference` beat times (seconds) at ±toleranceSeconds. */
export function beatFMeasure(estimated: ArrayLike<number>, reference: ArrayLike<number>, toleranceSeconds = 0.07): number {
  if (estimated.length === 0 || reference.length === 0) return estimated.length === reference.length ? 1 : 0;
  // Both lists ascending and beats far apart relative to the window: greedy two-pointer matching is optimal.
  let hits = 0;
  let j = 0;
  for (let i = 0; i < estimated.length; i++) {
    while (j < reference.length && reference[j] < estimated[i] - toleranceSeconds) j++;
    if (j < reference.length && Math.abs(reference[j] - estimated[i]) <= toleranceSeconds) {
      hits++;
      j++;
    }
  }
  const precision = hits / estimated.length;
  const recall = hits / reference.length;
  return precision + recall === 0 ? 0 : (2 * precision * recall) / (precision + recall);
}

/** Median signed offset estimated − nearest reference, seconds (over matched beats). */
export function medianOffsetSeconds(estimated: ArrayLike<number>, reference: ArrayLike<number>, toleranceSeconds = 0.07): number {
  const offsets: number[] = [];
  for (let i = 0; i < estimated.length; i++) {
    let best = Infinity;
    for (let j = 0; j < reference.length; j++) if (Math.abs(estimated[i] - reference[j]) < Math.abs(best)) best = estimated[i] - reference[j];
    if (Math.abs(best) <= toleranceSeconds) offsets.push(best);
  }
  offsets.sort((a, b) => a - b);
  return offsets.length ? offsets[offsets.length >> 1] : Number.NaN;
}
