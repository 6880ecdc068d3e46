//! The files that problems sent to the server may name: none on disk, but those held in
//! memory (the examples', the initial problem's and uploads, least recently used evicted past
//! a total cap), and, when the operator opens one, a folder read through
//! [`ksurv::problem::Within`].

use crate::error::ApiError;
use crate::Initial;
use ksurv::problem::{Disk, Files, Opened, Within};
use serde_json::Value;
use std::collections::HashMap;
use std::path::Path;
use std::sync::{Arc, Mutex};

/// Names of held files start with one of these: what the server gave out.
pub const UPLOADS: &str = "uploads/";
pub const EXAMPLES: &str = "examples/";
pub const INITIAL: &str = "initial/";

struct Entry {
    bytes: Arc<Vec<u8>>,
    /// Uploads count against the cap and may be evicted; the rest are pinned.
    upload: bool,
    last_used: u64,
}

/// The files held in memory.
pub struct Store {
    inner: Mutex<Inner>,
    cap: usize,
    folder: Option<Within>,
}

struct Inner {
    files: HashMap<String, Entry>,
    clock: u64,
    upload_bytes: usize,
}

/// Files read from disk for the initial problem, by their names in its rewritten JSON.
#[derive(Default)]
pub struct Preloaded(pub Vec<(String, Vec<u8>)>);

impl Store {
    pub fn new(cap: usize, folder: Option<Within>) -> Store {
        Store {
            inner: Mutex::new(Inner {
                files: HashMap::new(),
                clock: 0,
                upload_bytes: 0,
            }),
            cap,
            folder,
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Inner> {
        self.inner
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Holds a pinned file (examples', initial problem's).
    pub fn pin(&self, name: String, bytes: Vec<u8>) {
        let mut g = self.lock();
        g.files.insert(
            name,
            Entry {
                bytes: Arc::new(bytes),
                upload: false,
                last_used: 0,
            },
        );
    }

    /// Holds uploaded files, evicting the least recently used uploads past the cap. A set of
    /// files larger than the cap alone is refused.
    pub fn upload(&self, files: Vec<(String, Vec<u8>)>) -> Result<(), ApiError> {
        let total: usize = files.iter().map(|f| f.1.len()).sum();
        if total > self.cap {
            return Err(ApiError::status(
                axum::http::StatusCode::PAYLOAD_TOO_LARGE,
                format!(
                    "request: files: {total} bytes is over the server's upload cap of {} bytes",
                    self.cap
                ),
            ));
        }
        let mut g = self.lock();
        for (name, bytes) in files {
            g.clock += 1;
            let clock = g.clock;
            g.upload_bytes += bytes.len();
            if let Some(old) = g.files.insert(
                name,
                Entry {
                    bytes: Arc::new(bytes),
                    upload: true,
                    last_used: clock,
                },
            ) {
                if old.upload {
                    g.upload_bytes -= old.bytes.len();
                }
            }
        }
        while g.upload_bytes > self.cap {
            let Some(oldest) = g
                .files
                .iter()
                .filter(|(_, e)| e.upload)
                .min_by_key(|(_, e)| e.last_used)
                .map(|(k, _)| k.clone())
            else {
                break;
            };
            if let Some(e) = g.files.remove(&oldest) {
                g.upload_bytes -= e.bytes.len();
            }
        }
        Ok(())
    }

    fn get(&self, name: &str) -> Option<Arc<Vec<u8>>> {
        let mut g = self.lock();
        g.clock += 1;
        let clock = g.clock;
        g.files.get_mut(name).map(|e| {
            e.last_used = clock;
            e.bytes.clone()
        })
    }

    /// Bytes of uploads held.
    pub fn upload_bytes(&self) -> usize {
        self.lock().upload_bytes
    }
}

/// A held file's bytes as a reader.
struct Shared(Arc<Vec<u8>>, usize);

impl std::io::Read for Shared {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let rest = &self.0[self.1.min(self.0.len())..];
        let n = rest.len().min(buf.len());
        buf[..n].copy_from_slice(&rest[..n]);
        self.1 += n;
        Ok(n)
    }
}

impl Files for Store {
    fn open(&self, name: &str, file: &str, field: &str) -> ksurv::Result<Opened> {
        let key = normalise(name);
        if let Some(bytes) = self.get(&key) {
            let len = Some(bytes.len() as u64);
            return Ok(Opened {
                reader: Box::new(Shared(bytes, 0)),
                label: name.to_string(),
                len,
            });
        }
        let held = [UPLOADS, EXAMPLES, INITIAL]
            .iter()
            .any(|p| key.starts_with(p));
        match &self.folder {
            Some(folder) if !held => folder.open(name, file, field),
            _ => Err(ksurv::Error::input(
                file,
                field,
                format!(
                    "names the file `{}`, which this server does not hold: the server reads no files on disk (send the map inline or upload it{})",
                    ksurv::error::excerpt(name),
                    if self.folder.is_some() {
                        ", or name a file inside the folder it was given"
                    } else {
                        ", or start the server with a folder it may read"
                    }
                ),
            )),
        }
    }
}

/// A name with `./` segments and repeated slashes dropped, as keys are held.
pub fn normalise(name: &str) -> String {
    name.split('/')
        .filter(|s| !s.is_empty() && *s != ".")
        .collect::<Vec<_>>()
        .join("/")
}

/// The JSON fields of a problem that name files: `map.movingai`, `map.ros`, `map.osm`, and each
/// trap model's `image` (raster) and `file` (geojson).
pub fn file_fields(problem: &mut Value) -> Vec<&mut Value> {
    let mut out = Vec::new();
    let Some(top) = problem.as_object_mut() else {
        return out;
    };
    let mut map = None;
    let mut traps = None;
    for (k, v) in top.iter_mut() {
        match k.as_str() {
            "map" => map = Some(v),
            "traps" => traps = Some(v),
            _ => {}
        }
    }
    if let Some(Value::Object(m)) = map {
        for (k, v) in m.iter_mut() {
            if matches!(k.as_str(), "movingai" | "ros" | "osm") && v.is_string() {
                out.push(v);
            }
        }
    }
    let models: Vec<&mut Value> = match traps {
        Some(Value::Array(list)) => list.iter_mut().collect(),
        Some(v) => vec![v],
        None => vec![],
    };
    for m in models {
        if let Value::Object(o) = m {
            for (k, v) in o.iter_mut() {
                if matches!(k.as_str(), "image" | "file") && v.is_string() {
                    out.push(v);
                }
            }
        }
    }
    out
}

/// Renames every file `problem` names with `rename`.
pub fn rename_files(problem: &mut Value, rename: impl Fn(&str) -> String) {
    for v in file_fields(problem) {
        if let Value::String(s) = v {
            *s = rename(s);
        }
    }
}

/// The last component of a file name.
pub fn base_name(name: &str) -> &str {
    name.rsplit('/').next().unwrap_or(name)
}

/// Records what a problem reads through another source.
struct Recording<F> {
    inner: F,
    read: Mutex<Vec<(String, Vec<u8>)>>,
}

impl<F: Files> Files for Recording<F> {
    fn open(&self, name: &str, file: &str, field: &str) -> ksurv::Result<Opened> {
        use std::io::Read;
        let mut opened = self.inner.open(name, file, field)?;
        let mut bytes = Vec::new();
        // The library's readers apply the limits; this reads what they would, plus one byte.
        opened
            .reader
            .by_ref()
            .take(ksurv::maps::osm::MAX_OSM_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(|e| ksurv::Error::io(&opened.label, e))?;
        let len = Some(bytes.len() as u64);
        let shared = Arc::new(bytes.clone());
        self.read
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .push((normalise(name), bytes));
        Ok(Opened {
            reader: Box::new(Shared(shared, 0)),
            label: opened.label,
            len,
        })
    }
}

/// Reads the initial problem file and the files it names (checking it parses), and returns
/// its JSON with the names moved under [`INITIAL`] and the files to hold under those names.
pub fn preload(path: &Path) -> Result<(Initial, Preloaded), crate::ServeError> {
    let label = path.display().to_string();
    let mut value = ksurv::problem::read_json(path)?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let rec = Recording {
        inner: Disk { base },
        read: Mutex::new(Vec::new()),
    };
    ksurv::Problem::from_json_with(&value, &rec, &label)?;
    rename_files(&mut value, |n| normalise(&format!("{INITIAL}{n}")));
    let files = rec
        .read
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .into_iter()
        .map(|(n, b)| (normalise(&format!("{INITIAL}{n}")), b))
        .collect();
    let name = path
        .file_name()
        .map_or(label.clone(), |n| n.to_string_lossy().into_owned());
    Ok((
        Initial {
            name,
            problem: value,
        },
        Preloaded(files),
    ))
}
