//! Ranking: every built-in template fitted to one data set (or to every file of a folder),
//! sorted by error, as the comparison tables of Ngan et al. 2005.

use crate::FitError;
use crate::data::Data;
use crate::fit::{FitOptions, FitResult, fit};
use crate::template::{BUILTIN, Template};
use std::path::{Path, PathBuf};

/// One row of a ranking.
#[derive(Clone, Debug)]
pub struct Row {
    /// The data file (or name).
    pub data: String,
    pub model: String,
    pub result: Result<FitResult, FitError>,
}

impl Row {
    fn error(&self) -> f64 {
        self.result.as_ref().map(|r| r.error).unwrap_or(f64::INFINITY)
    }
}

/// Fit every built-in template to `data`, calling `progress` after each; rows sorted by error
/// (failures last).
pub fn rank(data: &Data, opts: &FitOptions, progress: &dyn Fn(&str)) -> Vec<Row> {
    let mut rows: Vec<Row> = BUILTIN
        .iter()
        .map(|(name, _, _)| {
            let t = Template::builtin(name).expect("built-in templates parse");
            let result = fit(data, &t, opts);
            progress(name);
            Row { data: data.name.clone(), model: name.to_string(), result }
        })
        .collect();
    rows.sort_by(|a, b| a.error().total_cmp(&b.error()));
    rows
}

/// `rank` over the data at `path` (`brdfkit fit PATH --all-models`): a data file, or a folder
/// whose data files are ranked one after another, each row's `data` the file's name. In a
/// folder a file that cannot be read is a row with its error; a single file that cannot be read
/// is the error. `progress(message, templates_done)` reports what is being fitted and how many
/// of the `files x templates` fits are done since the last call.
pub fn rank_path(path: &Path, opts: &FitOptions, progress: &dyn Fn(&str, u64)) -> Result<Vec<Row>, FitError> {
    let folder = path.is_dir();
    let files = if folder { data_files(path)? } else { vec![path.to_path_buf()] };
    let mut rows = Vec::new();
    for f in &files {
        let label = f.display().to_string();
        progress(&format!("loading {label}"), 0);
        let data = match Data::load(&label) {
            Ok(d) => d,
            Err(e) if folder => {
                progress(&label, BUILTIN.len() as u64);
                rows.push(Row { data: label, model: "-".into(), result: Err(e) });
                continue;
            }
            Err(e) => return Err(e),
        };
        let name = f.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or(label);
        let mut r = rank(&data, opts, &|m| progress(&format!("{name}: {m}"), 1));
        for row in &mut r {
            row.data = name.clone();
        }
        rows.extend(r);
    }
    Ok(rows)
}

/// The data files of a folder (`.binary`, `.brdf`, `.csv`, `.json`, `.toml`), sorted by name.
pub fn data_files(dir: &Path) -> Result<Vec<PathBuf>, FitError> {
    let rd = std::fs::read_dir(dir).map_err(|e| {
        FitError::new(format!("cannot read folder '{}': {}", dir.display(), brdfkit::material::io_reason(&e)))
    })?;
    let mut files: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .filter(|p| {
            matches!(
                p.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref(),
                Some("binary" | "brdf" | "csv" | "json" | "toml")
            )
        })
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(FitError::new(format!(
            "folder '{}' holds no data file (.binary, .brdf, .csv, .json or .toml)",
            dir.display()
        )));
    }
    Ok(files)
}

fn cell(r: &Row) -> (String, String, String) {
    match &r.result {
        Ok(f) => (format!("{:.6e}", f.error), f.params_line(), format!("{:.2}", f.seconds)),
        Err(e) => ("failed".into(), e.0.clone(), "-".into()),
    }
}

/// The ranking as an aligned text table (a `data` column when `with_data`).
pub fn table(rows: &[Row], metric: &str, with_data: bool) -> String {
    let mut lines: Vec<Vec<String>> = Vec::new();
    let mut head = vec![];
    if with_data {
        head.push("data".to_string());
    }
    head.extend([
        "rank".to_string(),
        "model".into(),
        format!("error ({metric})"),
        "seconds".into(),
        "parameters".into(),
    ]);
    lines.push(head);
    let mut rank = 0;
    let mut last = "";
    for r in rows {
        if r.data != last {
            rank = 0;
            last = &r.data;
        }
        rank += 1;
        let (e, p, s) = cell(r);
        let mut l = vec![];
        if with_data {
            l.push(r.data.clone());
        }
        l.extend([rank.to_string(), r.model.clone(), e, s, p]);
        lines.push(l);
    }
    let cols = lines[0].len();
    let widths: Vec<usize> = (0..cols).map(|c| lines.iter().map(|l| l[c].chars().count()).max().unwrap_or(0)).collect();
    let mut out = String::new();
    for l in &lines {
        let mut s = String::new();
        for (c, v) in l.iter().enumerate() {
            if c + 1 == cols {
                s.push_str(v);
            } else {
                s.push_str(&format!("{v:<w$}  ", w = widths[c]));
            }
        }
        out.push_str(s.trim_end());
        out.push('\n');
    }
    out
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

/// The ranking as CSV: data, rank, model, metric, error, seconds, parameters, material (JSON).
pub fn csv(rows: &[Row], metric: &str) -> String {
    let mut out = String::from("data,rank,model,metric,error,seconds,parameters,material\n");
    let mut rank = 0;
    let mut last = "";
    for r in rows {
        if r.data != last {
            rank = 0;
            last = &r.data;
        }
        rank += 1;
        let (e, p, s) = cell(r);
        let m = r.result.as_ref().map(|f| f.material.to_string()).unwrap_or_default();
        let e = if let Ok(f) = &r.result { format!("{:e}", f.error) } else { e };
        out.push_str(
            &[csv_field(&r.data), rank.to_string(), r.model.clone(), metric.into(), e, s, csv_field(&p), csv_field(&m)]
                .join(","),
        );
        out.push('\n');
    }
    out
}
