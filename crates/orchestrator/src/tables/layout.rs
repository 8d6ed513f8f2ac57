//! The layout of a table: its columns, in the order of the row struct's fields, each with its
//! Arrow type and its meaning. [`table_row!`] generates the layout from one list per table, so
//! that the schema, the writer, the reader and the column documentation cannot disagree; the
//! compiler checks the list against the struct (a struct literal must name every field, and a
//! column's declared type must be the field's type).

use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::Field;

/// Documentation of one column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ColumnDoc {
    /// The column's name, which is the row struct's field name.
    pub name: &'static str,
    /// `table.column`, e.g. `specimens.seed`.
    pub qualified_name: &'static str,
    /// The Arrow type (`Int64`, `Float64`, `Utf8`, `Boolean`).
    pub arrow_type: &'static str,
    pub nullable: bool,
    /// The Arrow type followed by `, nullable` for a nullable column.
    pub label: &'static str,
    /// Unit and meaning.
    pub meaning: &'static str,
}

/// A problem with one column of a table (a missing, mistyped or invalid column, or a value
/// that may not be written).
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct ColumnProblem {
    pub column: String,
    pub problem: String,
}

/// A row type that is one row of a Parquet table.
pub(crate) trait TableRow: Sized {
    /// The table's name: `specimens` or `timeseries`.
    const TABLE: &'static str;

    /// Every column, in field order.
    fn column_docs() -> Vec<ColumnDoc>;

    /// The Arrow fields, in field order.
    fn fields() -> Vec<Field>;

    /// The columns of `rows`, in field order.
    fn columns(rows: &[Self]) -> Vec<ArrayRef>;

    /// The rows of a batch whose columns have been checked against [`TableRow::fields`] by
    /// name and type; `first_row` is the batch's first row in the whole table.
    fn from_batch(batch: &RecordBatch, first_row: usize) -> Result<Vec<Self>, ColumnProblem>;

    /// Values that may not be written (checked before anything touches the disk).
    fn check(rows: &[Self]) -> Result<(), ColumnProblem>;
}

/// Implements [`TableRow`] for a row struct from its column list
/// `field: Type = "meaning",` (in field order) and a check function `fn(&[Row]) ->
/// Result<(), ColumnProblem>`. `metrics = FIELD in MODULE` appends the columns of a field
/// whose columns are not fixed (the metric registry's): MODULE provides `column_docs`,
/// `fields`, `columns` and `from_batch` for it.
macro_rules! table_row {
    (
        $row:ident, $table:literal, check = $check:path,
        { $( $field:ident : $ty:ty = $meaning:expr ),+ $(,)? }
        $(, metrics = $metrics:ident in $($values:ident)::+ )?
    ) => {
        impl $crate::tables::layout::TableRow for $row {
            const TABLE: &'static str = $table;

            fn column_docs() -> Vec<$crate::tables::layout::ColumnDoc> {
                use $crate::tables::column::Column;
                vec![$(
                    $crate::tables::layout::ColumnDoc {
                        name: stringify!($field),
                        qualified_name: concat!($table, ".", stringify!($field)),
                        arrow_type: <$ty as Column>::TYPE_NAME,
                        nullable: <$ty as Column>::NULLABLE,
                        label: <$ty as Column>::LABEL,
                        meaning: $meaning,
                    }
                ),+]
                .into_iter()
                $( .chain({ let _ = stringify!($metrics); $($values)::+::column_docs($table) }) )?
                .collect()
            }

            fn fields() -> Vec<::arrow_schema::Field> {
                use $crate::tables::column::Column;
                vec![$(
                    ::arrow_schema::Field::new(
                        stringify!($field),
                        <$ty as Column>::data_type(),
                        <$ty as Column>::NULLABLE,
                    )
                ),+]
                .into_iter()
                $( .chain({ let _ = stringify!($metrics); $($values)::+::fields() }) )?
                .collect()
            }

            fn columns(rows: &[Self]) -> Vec<::arrow_array::ArrayRef> {
                use $crate::tables::column::Column;
                vec![$( <$ty as Column>::to_array(rows.iter().map(|r| &r.$field)) ),+]
                    .into_iter()
                    $( .chain($($values)::+::columns(rows.iter().map(|r| &r.$metrics))) )?
                    .collect()
            }

            fn from_batch(
                batch: &::arrow_array::RecordBatch,
                first_row: usize,
            ) -> Result<Vec<Self>, $crate::tables::layout::ColumnProblem> {
                use $crate::tables::column::Column;
                use $crate::tables::layout::ColumnProblem;
                $(
                    let mut $field = {
                        let name = stringify!($field);
                        let array = batch.column_by_name(name).ok_or_else(|| ColumnProblem {
                            column: name.to_string(),
                            problem: "is missing".to_string(),
                        })?;
                        <$ty as Column>::from_array(array.as_ref(), first_row)
                            .map_err(|problem| ColumnProblem {
                                column: name.to_string(),
                                problem,
                            })?
                            .into_iter()
                    };
                )+
                $( let mut $metrics = $($values)::+::from_batch(batch, first_row)?
                    .into_iter(); )?
                let mut rows = Vec::with_capacity(batch.num_rows());
                for _ in 0..batch.num_rows() {
                    rows.push($row {
                        $( $field: $field
                            .next()
                            .expect("every column of a record batch has num_rows values"), )+
                        $( $metrics: $metrics
                            .next()
                            .expect("every column of a record batch has num_rows values"), )?
                    });
                }
                Ok(rows)
            }

            fn check(rows: &[Self]) -> Result<(), $crate::tables::layout::ColumnProblem> {
                $check(rows)
            }
        }
    };
}

pub(crate) use table_row;

/// Largest seed every reader holds exactly: 2^53 − 1 (an IEEE double's integer range;
/// JavaScript and pandas-via-JSON readers hold numbers as doubles), docs/tables.md §2.1.
pub const MAX_SEED: u64 = (1 << 53) - 1;

/// Seeds must lie in [0, 2^53 − 1].
pub(crate) fn check_seed(row: usize, seed: i64) -> Result<(), ColumnProblem> {
    if (0..=MAX_SEED as i64).contains(&seed) {
        Ok(())
    } else {
        Err(ColumnProblem {
            column: "seed".to_string(),
            problem: format!(
                "row {row} has seed {seed}; seeds must lie in 0..=2^53-1 ({MAX_SEED}) so that \
                 every reader holds them exactly"
            ),
        })
    }
}
