//! The table of a campaign: one row per run, as a Parquet file.
//!
//! Columns, in order: `run` (INT64, the run index), one DOUBLE per
//! dispersion (its draw: the value applied, or for a choice the option's
//! index), one optional DOUBLE per metric ([`super::metrics::METRICS`]; null
//! for a failed run or an undefined metric), `status` (UTF8: `ok` or
//! `failed`), `failure_time_s` (optional DOUBLE: the time the flight
//! stopped; null before take-off, e.g. a draw the scenario check refuses)
//! and `failure` (optional UTF8: why). Uncompressed, plain Parquet 1.0
//! pages: pandas, polars and pyarrow read it as it is. The file's key/value
//! metadata carry the campaign's identity ([`super::Campaign`]).
//!
//! Files are written to a temporary name and renamed when complete, so a
//! reader never sees half a file.

use eom_flight::error::{FlyError, io};
use parquet::basic::Compression;
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{EnabledStatistics, WriterProperties, WriterVersion};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::record::Field;
use parquet::schema::parser::parse_message_type;
use std::path::Path;
use std::sync::Arc;

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    /// Flown to the end.
    Ok,
    /// Stopped: at `time` s (`None`: before the flight started) for `reason`.
    Failed {
        /// Time, s.
        time: Option<f64>,
        /// Why.
        reason: String,
    },
}

/// One run.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Run index.
    pub run: u64,
    /// The draws, one per dispersion.
    pub drawn: Vec<f64>,
    /// The metrics ([`super::metrics::METRICS`] order; all `None` if failed).
    pub metrics: Vec<Option<f64>>,
    /// How it ended.
    pub status: Status,
}

/// The columns of a table: the dispersions' names, then the metrics'.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// Dispersion names.
    pub drawn: Vec<String>,
    /// Metric names.
    pub metrics: Vec<String>,
}

impl Layout {
    fn schema(&self) -> String {
        let mut s = String::from("message eom_dispersion {\n  REQUIRED INT64 run;\n");
        for d in &self.drawn {
            s += &format!("  REQUIRED DOUBLE {d};\n");
        }
        for m in &self.metrics {
            s += &format!("  OPTIONAL DOUBLE {m};\n");
        }
        s += "  REQUIRED BYTE_ARRAY status (UTF8);\n  OPTIONAL DOUBLE failure_time_s;\n  OPTIONAL BYTE_ARRAY failure (UTF8);\n}\n";
        s
    }
}

/// Rows per row group of a written file.
pub const ROW_GROUP: usize = 65536;

fn pq(path: &Path) -> impl Fn(parquet::errors::ParquetError) -> FlyError + '_ {
    move |e| FlyError::Io { path: path.to_path_buf(), error: std::io::Error::other(e.to_string()) }
}

/// One optional column: its values and definition levels.
fn optional(values: impl Iterator<Item = Option<f64>>) -> (Vec<f64>, Vec<i16>) {
    let (mut v, mut d) = (Vec::new(), Vec::new());
    for x in values {
        d.push(i16::from(x.is_some()));
        v.extend(x);
    }
    (v, d)
}

/// Writes `rows` (in the order given) with `layout` and the key/value
/// `metadata` to `path`, atomically. The bytes depend only on the
/// arguments (no time stamps).
pub fn write(path: &Path, layout: &Layout, rows: &[Row], metadata: &[(String, String)]) -> Result<(), FlyError> {
    let schema = Arc::new(parse_message_type(&layout.schema()).map_err(pq(path))?);
    let kv = metadata.iter().map(|(k, v)| KeyValue::new(k.clone(), v.clone())).collect();
    let props = Arc::new(
        WriterProperties::builder()
            .set_writer_version(WriterVersion::PARQUET_1_0)
            .set_compression(Compression::UNCOMPRESSED)
            .set_dictionary_enabled(false)
            .set_statistics_enabled(EnabledStatistics::Chunk)
            .set_created_by(format!("eom {}", env!("CARGO_PKG_VERSION")))
            .set_key_value_metadata(Some(kv))
            .build(),
    );
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("table");
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let _registered = eom_runtime::temporaries::Guard::new(&tmp);
    let file = std::fs::File::create(&tmp).map_err(io(&tmp))?;
    let result = (|| {
        let mut w = SerializedFileWriter::new(file, schema, props).map_err(pq(path))?;
        for group in rows.chunks(ROW_GROUP) {
            let mut g = w.next_row_group().map_err(pq(path))?;
            let mut column = 0usize;
            while let Some(mut c) = g.next_column().map_err(pq(path))? {
                let nd = layout.drawn.len();
                let nm = layout.metrics.len();
                if column == 0 {
                    let v: Vec<i64> = group.iter().map(|r| r.run as i64).collect();
                    c.typed::<Int64Type>().write_batch(&v, None, None).map_err(pq(path))?;
                } else if column <= nd {
                    let v: Vec<f64> = group.iter().map(|r| r.drawn[column - 1]).collect();
                    c.typed::<DoubleType>().write_batch(&v, None, None).map_err(pq(path))?;
                } else if column <= nd + nm {
                    let (v, d) = optional(group.iter().map(|r| r.metrics[column - 1 - nd]));
                    c.typed::<DoubleType>().write_batch(&v, Some(&d), None).map_err(pq(path))?;
                } else if column == nd + nm + 1 {
                    let v: Vec<ByteArray> = group
                        .iter()
                        .map(|r| ByteArray::from(if r.status == Status::Ok { "ok" } else { "failed" }))
                        .collect();
                    c.typed::<ByteArrayType>().write_batch(&v, None, None).map_err(pq(path))?;
                } else if column == nd + nm + 2 {
                    let (v, d) = optional(group.iter().map(|r| match &r.status {
                        Status::Failed { time, .. } => *time,
                        Status::Ok => None,
                    }));
                    c.typed::<DoubleType>().write_batch(&v, Some(&d), None).map_err(pq(path))?;
                } else {
                    let mut d = Vec::with_capacity(group.len());
                    let mut v = Vec::new();
                    for r in group {
                        match &r.status {
                            Status::Failed { reason, .. } => {
                                d.push(1);
                                v.push(ByteArray::from(reason.as_str()));
                            }
                            Status::Ok => d.push(0),
                        }
                    }
                    c.typed::<ByteArrayType>().write_batch(&v, Some(&d), None).map_err(pq(path))?;
                }
                c.close().map_err(pq(path))?;
                column += 1;
            }
            g.close().map_err(pq(path))?;
        }
        w.close().map_err(pq(path))?;
        Ok(())
    })();
    match result {
        Ok(()) => std::fs::rename(&tmp, path).map_err(io(path)),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// A table read back: its columns, rows and key/value metadata.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// The columns.
    pub layout: Layout,
    /// The rows, in file order.
    pub rows: Vec<Row>,
    /// Key/value metadata.
    pub metadata: Vec<(String, String)>,
}

/// Reads a table written by [`write`] (any other file: an error naming it).
pub fn read(path: &Path) -> Result<Table, FlyError> {
    let bad = |m: String| FlyError::Output { path: path.to_path_buf(), message: m };
    let file = std::fs::File::open(path).map_err(io(path))?;
    let reader = SerializedFileReader::new(file).map_err(|e| bad(format!("not a Parquet table: {e}")))?;
    let meta = reader.metadata().file_metadata();
    let metadata: Vec<(String, String)> = meta
        .key_value_metadata()
        .map(|kv| kv.iter().map(|k| (k.key.clone(), k.value.clone().unwrap_or_default())).collect())
        .unwrap_or_default();
    let names: Vec<String> = meta.schema_descr().columns().iter().map(|c| c.name().to_string()).collect();
    let n = names.len();
    if n < 4 || names[0] != "run" || names[n - 3..] != ["status", "failure_time_s", "failure"] {
        return Err(bad("not an eom dispersion table (unexpected columns)".into()));
    }
    let metric_start = names[1..n - 3].iter().position(|c| super::metrics::reserved(c)).map_or(n - 3, |i| i + 1);
    let layout = Layout { drawn: names[1..metric_start].to_vec(), metrics: names[metric_start..n - 3].to_vec() };
    let mut rows = Vec::with_capacity(meta.num_rows() as usize);
    for r in reader.get_row_iter(None).map_err(|e| bad(e.to_string()))? {
        let r = r.map_err(|e| bad(e.to_string()))?;
        let f: Vec<&Field> = r.get_column_iter().map(|(_, f)| f).collect();
        let num = |x: &Field| match x {
            Field::Double(v) => Ok(Some(*v)),
            Field::Null => Ok(None),
            other => Err(bad(format!("a number or null expected, found {other}"))),
        };
        let run = match f[0] {
            Field::Long(v) if *v >= 0 => *v as u64,
            other => return Err(bad(format!("column `run`: a run index expected, found {other}"))),
        };
        let drawn = f[1..metric_start]
            .iter()
            .map(|x| num(x)?.ok_or_else(|| bad(format!("run {run}: a draw is null"))))
            .collect::<Result<Vec<_>, _>>()?;
        let metrics = f[metric_start..n - 3].iter().map(|x| num(x)).collect::<Result<Vec<_>, _>>()?;
        let status = match (f[n - 3], f[n - 1]) {
            (Field::Str(s), _) if s == "ok" => Status::Ok,
            (Field::Str(s), reason) if s == "failed" => Status::Failed {
                time: num(f[n - 2])?,
                reason: match reason {
                    Field::Str(r) => r.clone(),
                    _ => String::new(),
                },
            },
            (other, _) => return Err(bad(format!("run {run}: status `ok` or `failed` expected, found {other}"))),
        };
        rows.push(Row { run, drawn, metrics, status });
    }
    Ok(Table { layout, rows, metadata })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_reads_back_as_written_with_nulls_and_failures() {
        let dir = std::env::temp_dir().join(format!("eom-table-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.parquet");
        let layout =
            Layout { drawn: vec!["a".into(), "b".into()], metrics: vec!["peak_qbar_pa".into(), "settling_s".into()] };
        let rows = vec![
            Row { run: 0, drawn: vec![1.5, -2.0], metrics: vec![Some(3.0), None], status: Status::Ok },
            Row {
                run: 7,
                drawn: vec![0.25, 1e300],
                metrics: vec![None, None],
                status: Status::Failed { time: Some(12.5), reason: "tumbling".into() },
            },
            Row {
                run: 9,
                drawn: vec![0.0, 0.0],
                metrics: vec![None, None],
                status: Status::Failed { time: None, reason: "bad draw".into() },
            },
        ];
        let meta = vec![("seed".to_string(), "42".to_string())];
        write(&path, &layout, &rows, &meta).unwrap();
        let t = read(&path).unwrap();
        assert_eq!(t.layout, layout);
        assert_eq!(t.rows, rows);
        assert!(t.metadata.contains(&meta[0]));
        // the same input gives the same bytes
        let first = std::fs::read(&path).unwrap();
        write(&path, &layout, &rows, &meta).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), first);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
