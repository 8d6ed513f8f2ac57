#!/usr/bin/env python3
"""Read the tables that `sphmc run` wrote with pyarrow and DuckDB (and pandas and polars when
installed), as an analyst would, and check them against what the Rust test expects.

Usage: check_run_tables.py DIR EXPECTED.json

DIR holds specimens.parquet and timeseries.parquet; EXPECTED.json (written by
tests/run_ensemble.rs from sphmc's own reader) gives, per table, the column names with Arrow
type and nullability, the row count, and per specimen its seed, variant, status, time-series
length and a few values. Each reader must see the same columns, types and row counts, filter
on `status` and `variant`, and agree on the values. Prints one summary line; exits 1 on any
mismatch and 2 when a required module is missing.
"""

import json
import math
import sys
from pathlib import Path

REQUIRED = ("pyarrow", "duckdb")
INSTALL = "pip install pyarrow duckdb pandas polars"
META_KEYS = (
    "sphmc.version",
    "sphmc.git_revision",
    "sphmc.ensemble",
    "sphmc.ensemble_sha256",
    "sphmc.thresholds",
    "sphmc.rng",
)

missing = []
for name in REQUIRED:
    try:
        __import__(name)
    except ImportError:
        missing.append(name)
if missing:
    print(
        f"check_run_tables: FAILED: missing Python module(s) {', '.join(missing)} for {sys.executable}; "
        f"install them ({INSTALL}) or set SPHMC_SKIP_PYTHON_TESTS=1 to skip this test"
    )
    sys.exit(2)

import duckdb  # noqa: E402
import pyarrow as pa  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402

try:
    import pandas as pd
except ImportError:
    pd = None
try:
    import polars as pl
except ImportError:
    pl = None

PYARROW_TYPES = {"Int64": pa.int64(), "Float64": pa.float64(), "Utf8": pa.string(), "Boolean": pa.bool_()}
DUCKDB_TYPES = {"Int64": "BIGINT", "Float64": "DOUBLE", "Utf8": "VARCHAR", "Boolean": "BOOLEAN"}
# Written down here independently of the Rust schema (docs/tables.md §1).
FIXED = {
    "specimens": {"seed": "Int64", "variant": "Utf8", "status": "Utf8", "message": "Utf8", "failed": "Boolean",
                  "crack_count": "Int64", "crushed_volume_m3": "Float64", "failure_time_s": "Float64",
                  "wall_seconds": "Float64"},
    "timeseries": {"seed": "Int64", "variant": "Utf8", "t_s": "Float64", "kinetic_energy_j": "Float64",
                   "wall_force_n": "Float64", "crack_count": "Int64", "max_damage": "Float64"},
}

problems = []


def check(ok, what):
    if not ok:
        problems.append(what)
    return ok


def same(reader, what, got, want):
    if isinstance(want, float) and isinstance(got, float):
        ok = got == want or (math.isnan(got) and math.isnan(want))
    else:
        ok = got == want
    return check(ok, f"{reader}: {what}: got {got!r}, expected {want!r}")


def null(v):
    return v is None or (isinstance(v, float) and math.isnan(v)) or (pd is not None and v is pd.NA)


def main(d, exp):
    spec, ts = d / "specimens.parquet", d / "timeseries.parquet"
    specimens = exp["specimens"]
    by_seed = {s["seed"]: s for s in specimens}
    ok_seeds = sorted(s["seed"] for s in specimens if s["status"] == "ok")

    # pyarrow: schema, types, nullability, compression, metadata, rows, filters.
    for path, table in ((spec, "specimens"), (ts, "timeseries")):
        r = f"pyarrow {path.name}"
        schema = pq.read_schema(path)
        cols = exp["columns"][table]
        same(r, "column names", schema.names, [c[0] for c in cols])
        for name, arrow_type, nullable in cols:
            if check(name in schema.names, f"{r}: no column {name}"):
                f = schema.field(name)
                same(r, f"type of {name}", f.type, PYARROW_TYPES[arrow_type])
                same(r, f"nullable of {name}", f.nullable, nullable)
        for name, arrow_type in FIXED[table].items():
            if check(name in schema.names, f"{r}: no column {name} (fixed list)"):
                same(r, f"type of {name} (fixed list)", schema.field(name).type, PYARROW_TYPES[arrow_type])
        pf = pq.ParquetFile(path)
        same(r, "rows", pf.metadata.num_rows, exp["rows"][table])
        for g in range(pf.metadata.num_row_groups):
            rg = pf.metadata.row_group(g)
            for c in range(rg.num_columns):
                same(r, f"compression of {rg.column(c).path_in_schema}", rg.column(c).compression, "ZSTD")
        kv = {k.decode(): v.decode() for k, v in (pf.metadata.metadata or {}).items()}
        for key in META_KEYS:
            check(key in kv, f"{r}: metadata {key} missing")
        if all(k in kv for k in META_KEYS):
            ens = json.loads(kv["sphmc.ensemble"])
            same(r, "ensemble name in metadata", ens["ensemble"]["name"], exp["ensemble_name"])
            rng = json.loads(kv["sphmc.rng"])
            for crate in ("rand", "rand_pcg", "rand_distr"):
                check(bool(rng.get(crate)), f"{r}: sphmc.rng has no {crate} version")
            check("crack_threshold" in json.loads(kv["sphmc.thresholds"]), f"{r}: no crack_threshold")
            same(r, "sphmc.version", kv["sphmc.version"], exp["version"])
    t = pq.read_table(spec)
    rows = t.to_pylist()
    same("pyarrow", "seeds in order", [x["seed"] for x in rows], [s["seed"] for s in specimens])
    for x in rows:
        e = by_seed[x["seed"]]
        for key in ("variant", "status", "crack_count", "crushed_volume_m3", "mass_digest"):
            same("pyarrow", f"seed {x['seed']} {key}", x[key], e[key])
    okt = pq.read_table(spec, filters=[("status", "=", "ok")])
    same("pyarrow", "seeds with status = ok", sorted(okt.column("seed").to_pylist()), ok_seeds)
    h = pq.read_table(ts, filters=[("variant", "=", "homogeneous")])
    same("pyarrow", "homogeneous time-series rows", h.num_rows, by_seed[0]["samples"])

    # DuckDB: SQL straight on the files.
    con = duckdb.connect()
    q = lambda sql: con.execute(sql).fetchall()  # noqa: E731
    desc = {row[0]: row[1] for row in con.execute(f"DESCRIBE SELECT * FROM '{spec}'").fetchall()}
    for name, arrow_type, _ in exp["columns"]["specimens"]:
        same("duckdb", f"type of {name}", desc.get(name), DUCKDB_TYPES[arrow_type])
    same("duckdb", "specimen rows", q(f"SELECT count(*) FROM '{spec}'")[0][0], exp["rows"]["specimens"])
    same("duckdb", "time-series rows", q(f"SELECT count(*) FROM '{ts}'")[0][0], exp["rows"]["timeseries"])
    same("duckdb", "status = 'ok' seeds",
         [r[0] for r in q(f"SELECT seed FROM '{spec}' WHERE status = 'ok' ORDER BY seed")], ok_seeds)
    same("duckdb", "status <> 'ok' rows",
         q(f"SELECT count(*) FROM '{spec}' WHERE status <> 'ok'")[0][0], len(specimens) - len(ok_seeds))
    same("duckdb", "baseline", q(f"SELECT seed, variant FROM '{spec}' WHERE variant = 'homogeneous'"),
         [(0, "homogeneous")])
    counts = dict(q(f"SELECT seed, count(*) FROM '{ts}' GROUP BY seed"))
    for s in specimens:
        same("duckdb", f"samples of seed {s['seed']}", counts.get(s["seed"], 0), s["samples"])
    joined = q(f"SELECT count(*) FROM '{spec}' s JOIN '{ts}' t USING (seed, variant) WHERE s.status = 'ok'")[0][0]
    same("duckdb", "joined ok rows", joined, sum(s["samples"] for s in specimens if s["status"] == "ok"))
    readers = ["pyarrow", "duckdb"]

    if pd is not None:
        df = pd.read_parquet(spec)
        same("pandas", "columns", list(df.columns), [c[0] for c in exp["columns"]["specimens"]])
        same("pandas", "dtype of seed", str(df["seed"].dtype), "int64")
        same("pandas", "status == 'ok' seeds", sorted(df[df["status"] == "ok"]["seed"].tolist()), ok_seeds)
        same("pandas", "time-series rows", len(pd.read_parquet(ts)), exp["rows"]["timeseries"])
        readers.append("pandas")
    if pl is not None:
        df = pl.read_parquet(spec)
        same("polars", "dtype of seed", str(df.schema["seed"]), "Int64")
        same("polars", "status == 'ok' seeds",
             sorted(df.filter(pl.col("status") == "ok")["seed"].to_list()), ok_seeds)
        same("polars", "time-series rows", pl.scan_parquet(ts).select(pl.len()).collect().item(),
             exp["rows"]["timeseries"])
        readers.append("polars")
    return readers


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print(__doc__)
        sys.exit(2)
    readers = main(Path(sys.argv[1]), json.loads(Path(sys.argv[2]).read_text()))
    if problems:
        print(f"check_run_tables: FAILED ({len(problems)} problems): " + " | ".join(problems[:20]))
        sys.exit(1)
    print(f"check_run_tables: OK ({', '.join(readers)})")
