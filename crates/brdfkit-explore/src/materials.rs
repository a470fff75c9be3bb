//! The materials the page lists, and turning a client's material into a BSDF.
//!
//! The list holds the built-in gallery, the materials named on the command line, every measured
//! file under `--data` (MERL `.binary`, Cornell `.brdf`, angle `.csv`) and every material
//! description there (`.json`, `.toml`, and `.jsonl` files of `{"name", "material"}` lines such as
//! fitted materials). A client sends a material as a listed id or as a description (JSON); the
//! files a description refers to (measured data, `.spd` spectra of conductors) are resolved
//! only under `--data` (see `paths`), or, for a material named on the command line, to exactly
//! the files that material named. Built BSDFs are cached (bounded), since a MERL table takes
//! about 0.1 s to load.

use crate::error::ApiError;
use crate::paths::DataRoot;
use brdfkit::Bsdf;
use brdfkit::material::{MaterialDesc, load_material};
use serde_json::{Value, json};
use std::collections::{HashMap, VecDeque};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// Where a listed material comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Group {
    Gallery,
    CommandLine,
    Data,
    Fitted,
}

/// One entry of the list.
#[derive(Clone, Debug)]
pub struct Entry {
    /// Stable id: `gallery/NAME`, `cli/N`, `data/REL[#NAME]`.
    pub id: String,
    pub name: String,
    pub group: Group,
    /// The description as the client sees it (file references as written, or relative to
    /// `--data` for data entries).
    pub material: Value,
    /// Where it came from, for people.
    pub source: String,
    /// File references of a command-line material: the string as written -> the canonical file.
    pub aliases: HashMap<String, PathBuf>,
    /// Why the entry cannot be used, if it cannot (it is listed anyway, with the reason).
    pub problem: Option<String>,
}

impl Entry {
    pub fn to_json(&self) -> Value {
        let mut v = json!({
            "id": self.id, "name": self.name, "group": self.group, "material": self.material,
            "source": self.source, "measured": contains_measured(&self.material),
        });
        if let Some(p) = &self.problem {
            v["problem"] = json!(p);
        }
        v
    }
}

/// Largest number of files looked at under `--data`.
pub const MAX_DATA_FILES: usize = 20_000;
/// Deepest folder level looked at under `--data`.
pub const MAX_DATA_DEPTH: usize = 8;
/// Largest description file read when listing.
const MAX_DESC_BYTES: u64 = 4 << 20;

/// The list, fixed at start-up.
pub struct Catalogue {
    pub entries: Vec<Entry>,
    by_id: HashMap<String, usize>,
    pub data: Option<DataRoot>,
}

impl Catalogue {
    /// Build the list. Command-line materials that cannot be read are an error (the server does
    /// not start); problems with files under `--data` are listed with the entry.
    pub fn new(cli: &[String], data: Option<DataRoot>) -> Result<Catalogue, String> {
        let mut entries = Vec::new();
        for (name, json) in brdfkit::catalog::GALLERY {
            let material: Value = serde_json::from_str(json).map_err(|e| format!("gallery {name}: {e}"))?;
            entries.push(Entry {
                id: format!("gallery/{name}"),
                name: name.to_string(),
                group: Group::Gallery,
                material,
                source: "built-in gallery".into(),
                aliases: HashMap::new(),
                problem: None,
            });
        }
        for (i, arg) in cli.iter().enumerate() {
            entries.extend(cli_entries(i, arg)?);
        }
        if let Some(root) = &data {
            scan_data(root, &mut entries);
        }
        let by_id = entries.iter().enumerate().map(|(i, e)| (e.id.clone(), i)).collect();
        Ok(Catalogue { entries, by_id, data })
    }

    pub fn get(&self, id: &str) -> Option<&Entry> {
        self.by_id.get(id).map(|&i| &self.entries[i])
    }

    /// Resolve a client's material (an id string, or a description with an optional `origin`
    /// id) into a description whose file references are canonical paths, and a cache key.
    pub fn resolve(&self, material: &Value, origin: Option<&str>) -> Result<Resolved, ApiError> {
        let (mut desc, origin_entry) = match material {
            Value::String(id) => {
                let e = self.get(id).ok_or_else(|| ApiError::not_found(format!("no material with id '{id}'")))?;
                (e.material.clone(), Some(e))
            }
            Value::Object(_) => {
                let o = match origin {
                    Some(id) => Some(
                        self.get(id)
                            .ok_or_else(|| ApiError::not_found(format!("origin: no material with id '{id}'")))?,
                    ),
                    None => None,
                };
                (material.clone(), o)
            }
            _ => {
                return Err(ApiError::bad_request(
                    "material: must be a material id (a string) or a description (an object)",
                ));
            }
        };
        if let (Value::String(_), Some(e)) = (material, origin_entry)
            && let Some(p) = &e.problem
        {
            return Err(ApiError::bad_request(format!("material '{}': {p}", e.id)));
        }
        let aliases = origin_entry.map(|e| &e.aliases);
        let mut measured = false;
        let mut err = None;
        visit_file_refs(&mut desc, "", &mut |path, is_measured, s| {
            if err.is_some() {
                return;
            }
            measured |= is_measured;
            let resolved = match aliases.and_then(|a| a.get(s.as_str())) {
                Some(p) => Ok(p.clone()),
                None => match &self.data {
                    Some(root) => root.resolve(s),
                    None => Err(ApiError::forbidden(format!(
                        "'{s}' refused: files are served only from under --data, and no --data folder was given"
                    ))),
                },
            };
            match resolved {
                Ok(p) => *s = p.to_string_lossy().into_owned(),
                Err(mut e) => {
                    e.message = format!("material.{path}: {}", e.message);
                    e.path = Some(format!("material.{path}"));
                    err = Some(e);
                }
            }
        });
        if let Some(e) = err {
            return Err(e);
        }
        let key = serde_json::to_string(&desc).unwrap_or_default();
        Ok(Resolved { desc, key, measured })
    }
}

/// A description ready to build: file references replaced by canonical paths.
pub struct Resolved {
    pub desc: Value,
    pub key: String,
    pub measured: bool,
}

/// Whether a description refers to measured data.
pub fn contains_measured(v: &Value) -> bool {
    match v {
        Value::Object(o) => {
            o.get("type").and_then(Value::as_str) == Some("measured") || o.values().any(contains_measured)
        }
        Value::Array(a) => a.iter().any(contains_measured),
        _ => false,
    }
}

/// Call `f(field path, is measured data, string)` for every file reference of a description:
/// the `file` of a measured material and string `eta` / `k` of a conductor (`.spd` spectra).
pub fn visit_file_refs(v: &mut Value, path: &str, f: &mut dyn FnMut(&str, bool, &mut String)) {
    match v {
        Value::Object(o) => {
            let t = o.get("type").and_then(Value::as_str).map(str::to_string);
            let join = |k: &str| if path.is_empty() { k.to_string() } else { format!("{path}.{k}") };
            match t.as_deref() {
                Some("measured") => {
                    if let Some(Value::String(s)) = o.get_mut("file") {
                        f(&join("file"), true, s);
                    }
                }
                Some("conductor") => {
                    for k in ["eta", "k"] {
                        if let Some(Value::String(s)) = o.get_mut(k) {
                            f(&join(k), false, s);
                        }
                    }
                }
                _ => {}
            }
            for (k, child) in o.iter_mut() {
                if child.is_object() || child.is_array() {
                    let p = join(k);
                    visit_file_refs(child, &p, f);
                }
            }
        }
        Value::Array(a) => {
            for (i, child) in a.iter_mut().enumerate() {
                visit_file_refs(child, &format!("{path}[{i}]"), f);
            }
        }
        _ => {}
    }
}

/// The measured formats by extension.
fn measured_ext(p: &Path) -> Option<&'static str> {
    match p.extension()?.to_str()?.to_ascii_lowercase().as_str() {
        "binary" => Some("merl"),
        "brdf" => Some("cornell"),
        "csv" => Some("csv"),
        _ => None,
    }
}

/// A fitted-material file: `{"material": {...}, "name": ...}` (or a bare description).
fn unwrap_fitted(v: Value) -> (Option<String>, Value, bool) {
    match v {
        Value::Object(mut o) if o.contains_key("material") && !o.contains_key("type") => {
            let name = o.get("name").and_then(Value::as_str).map(str::to_string);
            let m = o.remove("material").unwrap_or(Value::Null);
            (name, m, true)
        }
        other => (None, other, false),
    }
}

fn cli_entries(i: usize, arg: &str) -> Result<Vec<Entry>, String> {
    let p = Path::new(arg);
    let id = format!("cli/{i}");
    // A measured file named directly.
    if !arg.trim_start().starts_with('{') && measured_ext(p).is_some() {
        let canonical = p.canonicalize().map_err(|e| format!("'{arg}': {}", brdfkit::material::io_reason(&e)))?;
        let mut aliases = HashMap::new();
        aliases.insert(arg.to_string(), canonical);
        return Ok(vec![Entry {
            id,
            name: file_stem(p),
            group: Group::CommandLine,
            material: json!({"type": "measured", "file": arg}),
            source: arg.to_string(),
            aliases,
            problem: None,
        }]);
    }
    // A fitted-material file or a .jsonl of them.
    let ext = p.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
    if ext.as_deref() == Some("jsonl") || (ext.as_deref() == Some("json") && is_wrapper_file(p)) {
        let text = std::fs::read_to_string(p).map_err(|e| format!("'{arg}': {}", brdfkit::material::io_reason(&e)))?;
        let base = parent_of(p);
        let mut out = Vec::new();
        for (n, (name, m)) in wrapped_materials(&text, p)?.into_iter().enumerate() {
            let (material, aliases) = cli_aliases(m, &base)?;
            MaterialDesc::from_value(material.clone()).map_err(|e| format!("{arg}: {e}"))?;
            out.push(Entry {
                id: format!("{id}#{n}"),
                name: name.unwrap_or_else(|| format!("{} {n}", file_stem(p))),
                group: Group::Fitted,
                material,
                source: arg.to_string(),
                aliases,
                problem: None,
            });
        }
        return Ok(out);
    }
    let loaded = load_material(arg).map_err(|e| e.to_string())?;
    let base = loaded.base.clone().unwrap_or_else(|| PathBuf::from("."));
    let (material, aliases) = cli_aliases(loaded.desc.to_value(), &base)?;
    loaded.build().map_err(|e| e.to_string())?;
    let name = if arg.trim_start().starts_with('{') {
        format!("{} (command line)", loaded.desc.type_name())
    } else {
        file_stem(p)
    };
    Ok(vec![Entry { id, name, group: Group::CommandLine, material, source: loaded.source, aliases, problem: None }])
}

fn is_wrapper_file(p: &Path) -> bool {
    std::fs::read_to_string(p)
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        .is_some_and(|v| unwrap_fitted(v).2)
}

/// The materials of a fitted-material file: one JSON object, or one per line (`.jsonl`).
fn wrapped_materials(text: &str, p: &Path) -> Result<Vec<(Option<String>, Value)>, String> {
    let jsonl = p.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("jsonl"));
    let mut out = Vec::new();
    if jsonl {
        for (n, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let v: Value = serde_json::from_str(line).map_err(|e| format!("{}:{}: {e}", p.display(), n + 1))?;
            let (name, m, _) = unwrap_fitted(v);
            out.push((name, m));
        }
    } else {
        let v: Value = serde_json::from_str(text).map_err(|e| format!("{}: {e}", p.display()))?;
        let (name, m, _) = unwrap_fitted(v);
        out.push((name, m));
    }
    Ok(out)
}

/// The file references of a command-line material, resolved against its folder.
fn cli_aliases(mut material: Value, base: &Path) -> Result<(Value, HashMap<String, PathBuf>), String> {
    let mut aliases = HashMap::new();
    let mut err = None;
    visit_file_refs(&mut material, "", &mut |path, _, s| {
        let p = Path::new(s.as_str());
        let full = if p.is_absolute() { p.to_path_buf() } else { base.join(p) };
        match full.canonicalize() {
            Ok(c) => {
                aliases.insert(s.clone(), c);
            }
            Err(e) => {
                err.get_or_insert(format!("{path}: '{}': {}", full.display(), brdfkit::material::io_reason(&e)));
            }
        }
    });
    match err {
        Some(e) => Err(e),
        None => Ok((material, aliases)),
    }
}

fn parent_of(p: &Path) -> PathBuf {
    match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

fn file_stem(p: &Path) -> String {
    p.file_stem().and_then(|s| s.to_str()).unwrap_or("material").to_string()
}

/// Every file under the data folder that the explorer can open, in name order. Symbolic links
/// are followed only where they stay inside the folder.
fn scan_data(root: &DataRoot, out: &mut Vec<Entry>) {
    let mut files = Vec::new();
    let mut stack = vec![(root.path().to_path_buf(), 0usize)];
    while let Some((dir, depth)) = stack.pop() {
        let Ok(rd) = std::fs::read_dir(&dir) else { continue };
        let mut names: Vec<PathBuf> = rd.filter_map(|e| e.ok().map(|e| e.path())).collect();
        names.sort();
        for p in names {
            if files.len() >= MAX_DATA_FILES {
                break;
            }
            if p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with('.')) {
                continue;
            }
            let Ok(c) = p.canonicalize() else { continue };
            if !root.contains(&c) {
                continue;
            }
            if c.is_dir() {
                if depth < MAX_DATA_DEPTH {
                    stack.push((p, depth + 1));
                }
            } else if c.is_file() {
                // Keep the path as reached (through links inside the folder), relative to it.
                if let Ok(rel) = p.strip_prefix(root.path()) {
                    files.push((rel.to_path_buf(), c));
                }
            }
        }
    }
    files.sort();
    for (rel, canonical) in files {
        let rel_s: String = rel.components().filter_map(|c| c.as_os_str().to_str()).collect::<Vec<_>>().join("/");
        if measured_ext(&rel).is_some() {
            out.push(Entry {
                id: format!("data/{rel_s}"),
                name: file_stem(&rel),
                group: Group::Data,
                material: json!({"type": "measured", "file": rel_s}),
                source: format!("--data/{rel_s}"),
                aliases: HashMap::new(),
                problem: None,
            });
            continue;
        }
        let ext = rel.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
        if !matches!(ext.as_deref(), Some("json" | "jsonl" | "toml")) {
            continue;
        }
        if std::fs::metadata(&canonical).map(|m| m.len() > MAX_DESC_BYTES).unwrap_or(true) {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(&canonical) else { continue };
        let folder = rel.parent().map(Path::to_path_buf).unwrap_or_default();
        let list: Vec<(Option<String>, Value, bool)> = match ext.as_deref() {
            Some("toml") => match toml_desc(&text) {
                Some(v) => vec![(None, v, false)],
                None => continue,
            },
            Some("jsonl") => match wrapped_materials(&text, &rel) {
                Ok(l) => l.into_iter().map(|(n, m)| (n, m, true)).collect(),
                Err(_) => continue,
            },
            _ => match serde_json::from_str::<Value>(&text) {
                Ok(v) => vec![unwrap_fitted(v)],
                Err(_) => continue,
            },
        };
        let many = list.len() > 1;
        for (n, (name, mut material, fitted)) in list.into_iter().enumerate() {
            // Only objects that read as material descriptions are listed (other JSON is ignored).
            if MaterialDesc::from_value(material.clone()).is_err() {
                continue;
            }
            let problem = rebase_refs(&mut material, root, &folder).err();
            let id = if many {
                format!("data/{rel_s}#{}", name.clone().unwrap_or_else(|| n.to_string()))
            } else {
                format!("data/{rel_s}")
            };
            out.push(Entry {
                id,
                name: name.unwrap_or_else(|| file_stem(&rel)),
                group: if fitted { Group::Fitted } else { Group::Data },
                material,
                source: format!("--data/{rel_s}"),
                aliases: HashMap::new(),
                problem,
            });
        }
    }
}

fn toml_desc(text: &str) -> Option<Value> {
    MaterialDesc::from_toml_str(text).ok().map(|d| d.to_value())
}

/// Rewrite the file references of a description found under `--data` (relative to its own
/// folder) to paths relative to the data folder; an error if one leaves the folder.
fn rebase_refs(material: &mut Value, root: &DataRoot, folder: &Path) -> Result<(), String> {
    let mut err = None;
    visit_file_refs(material, "", &mut |path, _, s| {
        let p = Path::new(s.as_str());
        if p.is_absolute() {
            err.get_or_insert(format!("{path}: absolute path '{s}' refused: files are served only from under --data"));
            return;
        }
        match root.path().join(folder).join(p).canonicalize() {
            Ok(c) => match root.relative(&c) {
                Some(r) => *s = r,
                None => {
                    err.get_or_insert(format!("{path}: '{s}' resolves outside the --data folder"));
                }
            },
            Err(_) => {
                err.get_or_insert(format!("{path}: no file '{s}'"));
            }
        }
    });
    match err {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// A bounded cache of built BSDFs, least recently used out first. Measured tables weigh more.
pub struct BsdfCache {
    inner: Mutex<CacheInner>,
    /// One lock per description being built, so that concurrent requests for a material not
    /// yet cached build it once (a MERL table is 35 MB to read).
    building: Mutex<HashMap<String, Arc<Mutex<()>>>>,
}

struct CacheInner {
    map: HashMap<String, (Arc<Bsdf>, usize)>,
    order: VecDeque<String>,
    weight: usize,
}

/// Total weight the cache keeps: an analytic material weighs 1, a measured one 25.
pub const CACHE_WEIGHT: usize = 400;
const MEASURED_WEIGHT: usize = 25;

impl Default for BsdfCache {
    fn default() -> Self {
        BsdfCache {
            inner: Mutex::new(CacheInner { map: HashMap::new(), order: VecDeque::new(), weight: 0 }),
            building: Mutex::new(HashMap::new()),
        }
    }
}

impl BsdfCache {
    /// The BSDF of a resolved description, built (and validated) if not cached.
    pub fn get_or_build(&self, r: &Resolved) -> Result<Arc<Bsdf>, ApiError> {
        if let Some(b) = self.lookup(&r.key) {
            return Ok(b);
        }
        let gate = self.building.lock().unwrap_or_else(|p| p.into_inner()).entry(r.key.clone()).or_default().clone();
        let built = {
            let _g = gate.lock().unwrap_or_else(|p| p.into_inner());
            match self.lookup(&r.key) {
                Some(b) => Ok(b),
                None => self.build(r),
            }
        };
        self.building.lock().unwrap_or_else(|p| p.into_inner()).remove(&r.key);
        built
    }

    fn build(&self, r: &Resolved) -> Result<Arc<Bsdf>, ApiError> {
        let desc = MaterialDesc::from_value(r.desc.clone()).map_err(|e| ApiError::from_desc("material.", e))?;
        let bsdf = Arc::new(desc.build().map_err(|e| ApiError::from_desc("material.", e))?);
        let w = if r.measured { MEASURED_WEIGHT } else { 1 };
        let mut c = self.inner.lock().unwrap_or_else(|p| p.into_inner());
        if !c.map.contains_key(&r.key) {
            c.map.insert(r.key.clone(), (bsdf.clone(), w));
            c.order.push_back(r.key.clone());
            c.weight += w;
            while c.weight > CACHE_WEIGHT && c.order.len() > 1 {
                if let Some(old) = c.order.pop_front()
                    && let Some((_, ow)) = c.map.remove(&old)
                {
                    c.weight -= ow;
                }
            }
        }
        Ok(bsdf)
    }

    fn lookup(&self, key: &str) -> Option<Arc<Bsdf>> {
        let mut c = self.inner.lock().unwrap_or_else(|p| p.into_inner());
        let b = c.map.get(key)?.0.clone();
        if let Some(pos) = c.order.iter().position(|k| k == key) {
            let k = c.order.remove(pos)?;
            c.order.push_back(k);
        }
        Some(b)
    }

    /// Number of cached BSDFs.
    pub fn len(&self) -> usize {
        self.inner.lock().unwrap_or_else(|p| p.into_inner()).map.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
