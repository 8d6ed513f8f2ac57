"""Are two results folders' tables the same data?

    python tests/readers/same_data.py DIR_A DIR_B

Compares specimens.parquet, timeseries.parquet, summary.parquet and km.parquet of two folders
with pyarrow (a reader independent of sphmc): the same columns in the same order with the same
types, and every value bit for bit (floats compared by their IEEE bits, so NaN payloads and
signed zeros count). `wall_seconds` is left out: it is the specimen's wall-clock time and
differs between any two runs. File-level metadata must agree except the git revision (and the
physics hash, which includes nothing but physics and is compared as an ordinary key).
Prints one line per table and exits 1 on the first difference it reports.
"""

import sys

import pyarrow as pa
import pyarrow.parquet as pq

TABLES = ["specimens.parquet", "timeseries.parquet", "summary.parquet", "km.parquet"]
SKIP_COLUMNS = {"wall_seconds"}
SKIP_METADATA = {b"sphmc.git_revision", b"ARROW:schema"}


def bits(column):
    """A column as comparable values: floats by their bit patterns."""
    if pa.types.is_floating(column.type):
        return column.cast(pa.float64()).combine_chunks().view(pa.int64()).to_pylist()
    return column.to_pylist()


def compare(a_dir, b_dir, name):
    a = pq.read_table(f"{a_dir}/{name}")
    b = pq.read_table(f"{b_dir}/{name}")
    if a.schema.names != b.schema.names:
        return f"columns differ: {a.schema.names} vs {b.schema.names}"
    for field_a, field_b in zip(a.schema, b.schema):
        if field_a.type != field_b.type or field_a.nullable != field_b.nullable:
            return f"column {field_a.name}: {field_a} vs {field_b}"
    if a.num_rows != b.num_rows:
        return f"{a.num_rows} rows vs {b.num_rows}"
    for col in a.schema.names:
        if col in SKIP_COLUMNS:
            continue
        va, vb = bits(a[col]), bits(b[col])
        if va != vb:
            row = next(i for i, (x, y) in enumerate(zip(va, vb)) if x != y)
            return f"column {col} row {row}: {a[col][row]} vs {b[col][row]}"
    ma = {k: v for k, v in (a.schema.metadata or {}).items() if k not in SKIP_METADATA}
    mb = {k: v for k, v in (b.schema.metadata or {}).items() if k not in SKIP_METADATA}
    if ma != mb:
        keys = sorted(k.decode() for k in set(ma) | set(mb) if ma.get(k) != mb.get(k))
        return f"metadata differs in {keys}"
    skipped = sorted(SKIP_COLUMNS & set(a.schema.names))
    return None, a.num_rows, a.num_columns, skipped


def main():
    a_dir, b_dir = sys.argv[1], sys.argv[2]
    for name in TABLES:
        result = compare(a_dir, b_dir, name)
        if isinstance(result, str):
            print(f"{name}: DIFFERENT: {result}")
            sys.exit(1)
        _, rows, cols, skipped = result
        note = f" (not compared: {', '.join(skipped)})" if skipped else ""
        print(f"{name}: same data, {rows} rows x {cols} columns{note}")


if __name__ == "__main__":
    main()
