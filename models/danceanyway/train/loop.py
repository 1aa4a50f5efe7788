"""The training loop shared by every stage: data order, distribution, checkpoints, logs.

- Runs on CPU, one GPU, or several processes under `torchrun` (DistributedDataParallel;
  gloo on CPU, nccl on GPU; DistributedSampler decides each rank's windows).
- Checkpoints live outside the repository, in <runs>/<run-name>/<stage>/ckpt.pt. They
  are written every `save_every_minutes`, at each epoch's end and on SIGTERM/SIGINT;
  starting the same run name again resumes from the exact batch where it stopped.
- Losses go to train_losses.csv / val_losses.csv next to the checkpoint.
"""
from __future__ import annotations

import csv
import fcntl
import os
import signal
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import numpy as np
import torch
import torch.distributed as dist
from torch.nn.parallel import DistributedDataParallel
from torch.utils.data import DistributedSampler
from tqdm import tqdm

from .configs import TrainConfig
from .data import Dataset, sampling_weights, with_key_frames
from .stages import STAGE_TYPES, Stage

DEFAULT_RUNS = Path("~/.cache/danceanyway/runs").expanduser()


@dataclass
class DistContext:
    rank: int
    world: int
    device: torch.device

    @property
    def main(self) -> bool:
        return self.rank == 0


def init_distributed() -> DistContext:
    """From torchrun's environment; a plain `python -m` run is a world of one."""
    world = int(os.environ.get("WORLD_SIZE", "1"))
    local = int(os.environ.get("LOCAL_RANK", "0"))
    cuda = torch.cuda.is_available()
    device = torch.device(f"cuda:{local}" if cuda else "cpu")
    if cuda:
        torch.cuda.set_device(device)
    if world > 1 and not dist.is_initialized():
        dist.init_process_group(backend="nccl" if cuda else "gloo")
    return DistContext(rank=dist.get_rank() if world > 1 else 0, world=world, device=device)


class StopRequest:
    """Set by SIGTERM/SIGINT; the loop checkpoints and returns at the next step boundary."""

    def __init__(self) -> None:
        self.requested = False

    def __call__(self, signum: int, frame: object) -> None:
        self.requested = True

    @contextmanager
    def installed(self) -> Iterator["StopRequest"]:
        old = {s: signal.signal(s, self) for s in (signal.SIGTERM, signal.SIGINT)}
        try:
            yield self
        finally:
            for s, handler in old.items():
                signal.signal(s, handler)

    def agreed(self, ctx: DistContext) -> bool:
        """Whether any rank was asked to stop (all ranks must stop at the same step)."""
        if ctx.world == 1:
            return self.requested
        flag = torch.tensor([float(self.requested)], device=ctx.device)
        dist.all_reduce(flag, op=dist.ReduceOp.MAX)
        return bool(flag.item())


class CsvLog:
    def __init__(self, path: Path, enabled: bool) -> None:
        self.path, self.enabled, self.columns = path, enabled, None

    def write(self, row: dict[str, float | int]) -> None:
        if not self.enabled:
            return
        new = not self.path.exists()
        if self.columns is None:
            self.columns = list(row) if new else next(csv.reader(self.path.open()))
        with self.path.open("a", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=self.columns, extrasaction="ignore")
            if new:
                writer.writeheader()
            writer.writerow(row)


@dataclass
class Progress:
    epoch: int = 0
    batch: int = 0  # next batch index within the epoch
    step: int = 0  # optimization steps done in total
    train_seconds: float = 0.0
    done: bool = False


def stage_dir(runs: Path, run_name: str, stage: str) -> Path:
    return runs / run_name / stage


@contextmanager
def run_lock(folder: Path, enabled: bool) -> Iterator[None]:
    """One trainer per run and stage: a second one would overwrite the first's checkpoints."""
    if not enabled:
        yield
        return
    with (folder / "lock").open("a+") as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            f.seek(0)
            raise RuntimeError(f"{folder} is being trained by another process (pid {f.read().strip() or '?'}); "
                               "wait for it or stop it (it resumes when started again)") from None
        f.truncate(0)
        f.write(str(os.getpid()))
        f.flush()
        yield


def save_checkpoint(path: Path, stage: Stage, cfg: TrainConfig, progress: Progress, data: Dataset) -> None:
    state = {
        "stage": stage.name, "config": cfg, "progress": progress, "skeleton": data.skeleton.to_dict(),
        "data_root": str(data.root),
        "models": {k: m.state_dict() for k, m in stage.models.items()},
        "optimizers": {k: o.state_dict() for k, o in stage.optimizers.items()},
        "rng": torch.get_rng_state(),
    }
    tmp = path.with_suffix(".tmp")
    torch.save(state, tmp)
    tmp.replace(path)  # atomic: a kill during the save leaves the previous checkpoint


def load_checkpoint(path: Path) -> dict:
    return torch.load(path, map_location="cpu", weights_only=False)


def _batches(n: int, ctx: DistContext, batch_size: int, seed: int, epoch: int,
             weights: np.ndarray | None = None) -> list[list[int]]:
    """One epoch's batches for this rank: a permutation of the windows, or (weights) n draws
    with replacement, seeded by (seed, epoch) alone so a resumed run sees the same batches."""
    if weights is None:
        sampler = DistributedSampler(range(n), num_replicas=ctx.world, rank=ctx.rank, shuffle=True, seed=seed,
                                     drop_last=True)
        sampler.set_epoch(epoch)
        order = list(sampler)
    else:
        per_rank = n // ctx.world
        g = torch.Generator().manual_seed(seed * 100_003 + epoch)
        draws = torch.multinomial(torch.as_tensor(weights, dtype=torch.float64), per_rank * ctx.world,
                                  replacement=True, generator=g)
        order = draws[ctx.rank * per_rank:(ctx.rank + 1) * per_rank].tolist()
    usable = len(order) - len(order) % batch_size
    return [order[i:i + batch_size] for i in range(0, usable, batch_size)]


def _validate(stage: Stage, data: Dataset, ctx: DistContext, batch_size: int, max_windows: int) -> dict[str, float]:
    n = min(len(data.val), max_windows)
    if n == 0:
        return {}
    stage.run = dict(stage.models)  # no DDP collectives: only rank 0 validates
    for m in stage.models.values():
        m.eval()
    sums: dict[str, float] = {}
    with torch.no_grad():
        for i in range(0, n, batch_size):
            idx = list(range(i, min(i + batch_size, n)))
            for k, v in stage.val_losses(data.val.take(idx, ctx.device)).items():
                sums[k] = sums.get(k, 0.0) + v * len(idx)
    for m in stage.models.values():
        m.train()
    return {k: v / n for k, v in sums.items()}


def train_stage(
    stage_name: str,
    cfg: TrainConfig,
    data: Dataset,
    run_name: str,
    runs: Path = DEFAULT_RUNS,
    max_steps: int | None = None,
    progress_bar: bool = True,
    val_max_windows: int = 256,
) -> Path:
    """Train one stage to its configured epochs (or max_steps more steps); returns the checkpoint."""
    out = stage_dir(runs, run_name, stage_name)
    out.mkdir(parents=True, exist_ok=True)
    with run_lock(out, int(os.environ.get("RANK", "0")) == 0):
        return _train_stage(stage_name, cfg, data, run_name, runs, max_steps, progress_bar, val_max_windows)


def _train_stage(
    stage_name: str,
    cfg: TrainConfig,
    data: Dataset,
    run_name: str,
    runs: Path,
    max_steps: int | None,
    progress_bar: bool,
    val_max_windows: int,
) -> Path:
    ctx = init_distributed()
    out = stage_dir(runs, run_name, stage_name)
    ckpt_path = out / "ckpt.pt"
    torch.manual_seed(cfg.run.seed)  # identical initial weights on every rank
    resumed = load_checkpoint(ckpt_path) if ckpt_path.exists() else None
    if resumed is not None:
        epochs = cfg.optim(stage_name).epochs
        adv_off = getattr(cfg.loss, "adv_off_epochs", 0)
        cfg = resumed["config"]  # the run's own config wins; only the epoch counts may grow
        cfg.optim(stage_name).epochs = max(epochs, cfg.optim(stage_name).epochs)
        cfg.loss.adv_off_epochs = max(adv_off, getattr(cfg.loss, "adv_off_epochs", 0))
    data = with_key_frames(data, int(getattr(cfg.bps, "key_subdivision", 1)), cfg.bps.max_beats)
    stage = STAGE_TYPES[stage_name](cfg, data)
    if stage_name == "rps" and float(getattr(cfg.loss, "rps_bps_keys", 0.0)) > 0 and cfg.ablation.use_bps:
        bps_ckpt = stage_dir(runs, getattr(cfg.loss, "rps_bps_keys_run", "") or run_name, "bps") / "ckpt.pt"
        if not bps_ckpt.exists():
            raise FileNotFoundError(f"loss.rps_bps_keys trains RPS on BPS's key poses: {bps_ckpt} does not exist; "
                                    "train the bps stage of that run first (or set loss.rps_bps_keys_run)")
        stage.attach_bps(load_checkpoint(bps_ckpt))
    progress = Progress()
    if resumed is not None:
        for k, m in stage.models.items():
            m.load_state_dict(resumed["models"][k])
        for k, o in stage.optimizers.items():
            o.load_state_dict(resumed["optimizers"][k])
        progress = resumed["progress"]
        torch.set_rng_state(resumed["rng"])
        progress.done = False
    else:
        torch.manual_seed(cfg.run.seed * 1000 + 1)
    if ctx.world > 1:
        torch.manual_seed(torch.initial_seed() + ctx.rank)  # different noise per rank
    for m in stage.models.values():
        m.to(ctx.device).train()
    for o in stage.optimizers.values():  # optimizer state follows its parameters' device
        for s in o.state.values():
            for k, v in s.items():
                if isinstance(v, torch.Tensor) and k != "step":
                    s[k] = v.to(ctx.device)
    wrap = (lambda m: DistributedDataParallel(m, device_ids=[ctx.device] if ctx.device.type == "cuda" else None)) \
        if ctx.world > 1 else (lambda m: m)
    run_modules = {k: wrap(m) for k, m in stage.models.items()}
    stage.run = dict(run_modules)

    optim = cfg.optim(stage_name)
    sampling = getattr(cfg, "sampling", None)  # checkpoints from before the switch have none
    weights = sampling_weights(data.train_genres, sampling.genre_balance if sampling is not None else 0.0)
    per_epoch = len(_batches(len(data.train), ctx, optim.batch_size, cfg.run.seed, 0, weights))
    if per_epoch == 0:
        raise ValueError(f"{stage_name}: {len(data.train)} windows give no batch of {optim.batch_size} per rank")
    train_log = CsvLog(out / "train_losses.csv", ctx.main)
    val_log = CsvLog(out / "val_losses.csv", ctx.main)
    total = optim.epochs * per_epoch
    bar = tqdm(total=total, initial=min(progress.step, total), desc=f"{run_name}/{stage_name}",
               disable=not (progress_bar and ctx.main), mininterval=5.0, dynamic_ncols=True)
    last_save = time.monotonic()
    steps_here = 0
    stop = StopRequest()

    def save() -> None:
        nonlocal last_save
        if ctx.main:
            save_checkpoint(ckpt_path, stage, cfg, progress, data)
        last_save = time.monotonic()

    with stop.installed():
        while progress.epoch < optim.epochs:
            batches = _batches(len(data.train), ctx, optim.batch_size, cfg.run.seed, progress.epoch, weights)
            stage.epoch = progress.epoch
            while progress.batch < len(batches):
                started = time.monotonic()
                losses = stage.train_step(data.train.take(batches[progress.batch], ctx.device), progress.step)
                progress.train_seconds += time.monotonic() - started
                progress.batch += 1
                progress.step += 1
                steps_here += 1
                bar.update(1)
                if progress.step % cfg.run.log_every_steps == 0:
                    bar.set_postfix({k: f"{v:.4f}" for k, v in losses.items()}, refresh=False)
                    train_log.write({"step": progress.step, "epoch": progress.epoch,
                                     "train_seconds": round(progress.train_seconds, 2), **losses})
                if stop.agreed(ctx) or (max_steps is not None and steps_here >= max_steps):
                    save()
                    bar.close()
                    return ckpt_path
                if time.monotonic() - last_save > 60 * cfg.run.save_every_minutes:
                    save()
            if ctx.main:
                val = _validate(stage, data, ctx, max(optim.batch_size, 32), val_max_windows)
                stage.run = dict(run_modules)
                if val:
                    val_log.write({"step": progress.step, "epoch": progress.epoch, **val})
            progress.epoch += 1
            progress.batch = 0
            save()
    progress.done = True
    save()
    bar.close()
    return ckpt_path
