// fixture.json (written by the model export): fixed inputs and PyTorch's outputs for each
// network, one window chained BPS → RPS → traj. Checking it proves this runtime computes
// what the trained networks compute (docs/ARCHITECTURE.md "Models").
import type { HostTensor } from './onnx.ts';
import { FieldReader, MODEL_NAMES, type ModelName } from './spec.ts';

interface FixtureTensor {
  readonly name: string;
  readonly tensor: HostTensor;
}

export interface ParityFixture {
  readonly tolerance: number;
  readonly models: Readonly<Record<ModelName, { inputs: FixtureTensor[]; outputs: FixtureTensor[] }>>;
}

export function parseFixture(json: unknown, file = 'fixture.json'): ParityFixture {
  const r = new FieldReader(file, json);
  const mr = r.object('models');
  const tensors = (list: FieldReader, key: string): FixtureTensor[] =>
    list.array(key, (v, field) => {
      const t = new FieldReader(file, v, field);
      const dims = t.numbers('shape', undefined, true);
      const size = dims.reduce((a, b) => a * b, 1);
      const dtype = t.string('dtype');
      const data = t.numbers('data', size);
      if (dtype === 'int64') return { name: t.string('name'), tensor: { data: BigInt64Array.from(data, BigInt), dims } };
      if (dtype !== 'float32') return t.fail(`${field}.dtype`, '"float32" or "int64"', dtype);
      return { name: t.string('name'), tensor: { data: Float32Array.from(data), dims } };
    });
  const models = {} as Record<ModelName, { inputs: FixtureTensor[]; outputs: FixtureTensor[] }>;
  for (const name of MODEL_NAMES) {
    const m = mr.object(name);
    models[name] = { inputs: tensors(m, 'inputs'), outputs: tensors(m, 'outputs') };
  }
  return { tolerance: r.number('tolerance', { min: 0 }), models };
}

/** Largest |ours − reference| per network output, running each network on the fixture's inputs. */
export async function fixtureDifferences(
  run: (name: ModelName, feeds: Record<string, HostTensor>) => Promise<Record<string, Float32Array>>,
  fixture: ParityFixture,
): Promise<Record<string, number>> {
  const result: Record<string, number> = {};
  for (const name of MODEL_NAMES) {
    const feeds: Record<string, HostTensor> = {};
    for (const input of fixture.models[name].inputs) feeds[input.name] = input.tensor;
    const outputs = await run(name, feeds);
    for (const expected of fixture.models[name].outputs) {
      const ours = outputs[expected.name];
      const want = expected.tensor.data;
      if (!ours || ours.length !== want.length) throw new Error(`${name}: output "${expected.name}" has ${ours?.length ?? 0} values, fixture ${want.length}`);
      let worst = 0;
      for (let i = 0; i < ours.length; i++) worst = Math.max(worst, Math.abs(ours[i] - Number(want[i])));
      result[`${name}.${expected.name}`] = worst;
    }
  }
  return result;
}
