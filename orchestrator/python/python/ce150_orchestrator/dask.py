"""A sweep on a Dask cluster: the runs split into chunks, each chunk one task that runs on a
worker with this package (``sweep(spec, first=..., count=...)``), the chunks' tables put back
together in run order. Each run's values depend only on the spec and its index, so the table
equals the local sweep's, whatever the chunks and wherever they run.

    from dask.distributed import Client
    from ce150_orchestrator.dask import sweep_on_dask

    client = Client("tcp://scheduler:8786")          # or a LocalCluster, or dask-jobqueue
    table = sweep_on_dask("sweeps/02-monte-carlo-plant.toml", client, chunk_size=50)

Every worker needs this package installed (its own data has the study's systems and FMUs);
other systems must be reachable from every worker (pass ``system_dirs`` with a path every worker
sees, e.g. a shared file system).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, List, Optional, Sequence, Tuple, Union

from . import PathLike, _dirs, _native, read_table, spec_text

if TYPE_CHECKING:
    from dask.distributed import Client
    from pandas import DataFrame

__all__ = ["sweep_on_dask", "chunks"]


def chunks(runs: int, chunk_size: int) -> List[Tuple[int, int]]:
    """``[(first, count), ...]`` covering ``0..runs`` in order."""
    if chunk_size < 1:
        raise ValueError(f"chunk_size must be at least 1, got {chunk_size}")
    return [(first, min(chunk_size, runs - first)) for first in range(0, runs, chunk_size)]


def _run_chunk(text: str, file: str, first: int, count: int, jobs: Optional[int],
               system_dirs: List[str]) -> bytes:
    table, _, _ = _native.sweep_csv(text, file, first, count, jobs, system_dirs, False)
    return table


def sweep_on_dask(spec: PathLike, client: Client, chunk_size: Optional[int] = None,
                  jobs_per_task: Optional[int] = 1, system_dirs: Sequence[PathLike] = (),
                  raw: bool = False) -> Union[DataFrame, bytes]:
    """Runs sweep ``spec`` (a path or TOML text) on the Dask ``client``'s workers, like
    ``orchestrator sweep SPEC`` (the same table).

    ``chunk_size`` runs per task (default: about four tasks per worker thread, so the
    scheduler can balance); ``jobs_per_task`` threads per task (1: let Dask spread the tasks
    over its worker threads). Returns the table as a DataFrame (``raw=True``: the CSV bytes,
    equal to ``orchestrator sweep``'s file).
    """
    text, file = spec_text(spec)
    dirs = _dirs(system_dirs)
    runs = _native.sweep_runs(text, file, dirs)
    if chunk_size is None:
        threads = max(1, sum(client.nthreads().values()))
        chunk_size = max(1, -(-runs // (4 * threads)))
    parts = chunks(runs, chunk_size)
    futures = [client.submit(_run_chunk, text, file, first, count, jobs_per_task, dirs,
                             pure=False, key=f"ce150-sweep-{first}-{count}-{id(parts)}")
               for first, count in parts]
    tables = client.gather(futures)
    # Every chunk has the header; keep the first.
    body = [t.split(b"\n", 1)[1] if i else t for i, t in enumerate(tables)]
    csv = b"".join(body)
    return csv if raw else read_table(csv)
