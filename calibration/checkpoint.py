"""The checkpoint of a calibration run: ``checkpoint.pkl`` (the pickled state: stage, jobs
with their pymoo algorithms, tracks, stage results, reference states) and a JSON sidecar
for people, both written atomically after every generation."""
from __future__ import annotations

import json
import os
import time as _time
from pathlib import Path

import numpy as np

from .optimize import Job, dumps, loads
from .problem import ProblemError

CHECKPOINT_FORMAT = 1


class Checkpoint:
    def __init__(self, out: Path, digest: str):
        self.path = out / "checkpoint.pkl"
        self.json = out / "checkpoint.json"
        self.digest = digest

    def load(self):
        if not self.path.exists():
            return None
        state = loads(self.path.read_bytes())
        if state.get("format") != CHECKPOINT_FORMAT:
            raise ProblemError(f"{self.path}: checkpoint of another format; remove it to "
                               "start again")
        if state.get("digest") != self.digest:
            raise ProblemError(f"{self.path}: the checkpoint belongs to another problem (the "
                               "problem file, its measurements or the rig changed); remove it "
                               "or run without --resume to start again")
        return state

    def save(self, state: dict):
        state = dict(state, format=CHECKPOINT_FORMAT, digest=self.digest)
        blob = dumps(state)
        _atomic_write(self.path, blob)
        side = {"format": CHECKPOINT_FORMAT, "digest": self.digest, "stage": state["stage"],
                "written": _time.strftime("%Y-%m-%d %H:%M:%S"),
                "jobs": [_job_json(j) for j in (state.get("jobs") or [])],
                "tracks": state.get("tracks"), "stage_results": state.get("stage_results")}
        _atomic_write(self.json, json.dumps(side, indent=1, default=_jsonable).encode())


def _job_json(j: Job):
    alg = j.alg
    if alg is None:             # a refinement-only stage
        return {"name": j.name, "generation": 0, "done": j.done, "evals": j.evals,
                "history": j.history}
    d = {"name": j.name, "generation": int(alg.n_iter - 1) if alg.n_iter else 0,
         "done": j.done, "evals": j.evals, "history": j.history}
    if alg.pop is not None and len(alg.pop):
        d["population"] = {"X": alg.pop.get("X").tolist(), "F": alg.pop.get("F").tolist()}
    if alg.random_state is not None:
        d["rng"] = alg.random_state.bit_generator.state
    return d


def _jsonable(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    return str(o)


def _atomic_write(path: Path, data: bytes):
    tmp = path.with_name(path.name + ".part")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
