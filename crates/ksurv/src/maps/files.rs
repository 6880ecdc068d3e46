//! Where the files that a problem names are read from: a policy the caller chooses.
//!
//! A problem file names other files: its map (`map.movingai`, `map.ros` and the image its YAML
//! names, `map.osm`) and the data of some trap models (a `raster` model's `image`, a `geojson`
//! model's `file`). A command line reads them from disk, next to the problem; a server that
//! parses problems sent by others must not let them read whatever they name. So every such read
//! goes through a [`Files`] (`Problem::from_json_with`):
//!
//! * [`Disk`]: names relative to a folder, absolute names as they are (`Problem::from_json`);
//! * [`Within`]: one folder, read-only, with no name (`..`, an absolute path, a symlink)
//!   escaping it;
//! * [`NoFiles`]: every name refused, for problems that must give their data inline;
//! * or any implementation of the trait, such as an in-memory store of uploads.
//!
//! A `Files` only opens; the readers apply each format's size limit to the reader it returns, so
//! a file past its limit is refused (`too large: more than N bytes`) whatever its source.
//!

use crate::error::excerpt;
use crate::{Error, Result};
use std::io::Read;
use std::path::{Component, Path, PathBuf};

/// Where the files that a problem names are read from.
///
/// ```
/// use ksurv::maps::files::{Files, Opened};
/// use ksurv::maps::MapSource;
/// use std::collections::HashMap;
///
/// /// Uploaded files, by the names the problem gives them.
/// struct Store(HashMap<String, Vec<u8>>);
///
/// impl Files for Store {
///     fn open(&self, name: &str, file: &str, field: &str) -> ksurv::Result<Opened> {
///         match self.0.get(name) {
///             Some(bytes) => Ok(Opened::from_bytes(bytes.clone(), name)),
///             None => Err(ksurv::Error::input(file, field, "no such upload")),
///         }
///     }
/// }
///
/// let map = "type octile\nheight 2\nwidth 3\nmap\n...\n...\n";
/// let store = Store(HashMap::from([("a.map".to_string(), map.as_bytes().to_vec())]));
/// let source = MapSource::MovingAi { path: "a.map".into(), neighborhood: 4 };
/// let map = ksurv::maps::load_with(&source, &store, "upload").unwrap();
/// assert_eq!(map.graph.num_vertices(), 6);
/// // A problem naming `a.map` reads it the same way: `Problem::from_json_with(&json, &store, ..)`.
/// ```
pub trait Files: Send + Sync {
    /// Opens the file `name` as the problem writes it (`field` of problem `file` names it, for
    /// errors).
    ///
    /// Names are relative to the problem's folder (or the store's root); a ROS image is named
    /// relative to its YAML's name, joined by the caller (`maps/a.yaml` and `a.pgm` give
    /// `maps/a.pgm`; an absolute image path is passed as it is). A refusal should be an
    /// [`Error::Input`] naming `file` and `field`.
    fn open(&self, name: &str, file: &str, field: &str) -> Result<Opened>;
}

/// An opened file: a reader and the label its errors use (a path, or the store's name).
pub struct Opened {
    /// The file's bytes. Readers stop at their format's size limit, so it may be endless.
    pub reader: Box<dyn Read + Send>,
    /// What errors about the file's content call it.
    pub label: String,
    /// The file's length if known, only a hint for how much memory to reserve (capped by the
    /// reader's limit, so a wrong hint costs nothing).
    pub len: Option<u64>,
}

impl Opened {
    /// A file of bytes held in memory (a `Vec<u8>`, an `Arc<[u8]>`, a `&'static [u8]`...).
    ///
    /// ```
    /// use std::io::Read;
    /// let mut o = ksurv::maps::files::Opened::from_bytes(b"abc".to_vec(), "upload 1");
    /// let mut s = String::new();
    /// o.reader.read_to_string(&mut s).unwrap();
    /// assert_eq!((s.as_str(), o.label.as_str(), o.len), ("abc", "upload 1", Some(3)));
    /// ```
    pub fn from_bytes<B>(bytes: B, label: impl Into<String>) -> Opened
    where
        B: AsRef<[u8]> + Send + 'static,
    {
        let len = bytes.as_ref().len() as u64;
        Opened {
            reader: Box::new(std::io::Cursor::new(bytes)),
            label: label.into(),
            len: Some(len),
        }
    }
}

impl std::fmt::Debug for Opened {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Opened")
            .field("label", &self.label)
            .field("len", &self.len)
            .finish_non_exhaustive()
    }
}

/// Files on disk: relative names against `base`, absolute names as they are. What
/// `Problem::from_json` reads through, with `base` the problem
/// file's folder.
///
/// Directories, sockets, block devices and named pipes are refused
/// ([`open_input`]); labels are the joined paths.
///
/// ```
/// use ksurv::maps::files::{Disk, Files};
/// let disk = Disk { base: std::env::temp_dir() };
/// let e = disk.open("no-such-ksurv-file.map", "p.json", "map.movingai").unwrap_err();
/// assert!(e.to_string().contains("no-such-ksurv-file.map"), "{e}");
/// ```
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Disk {
    /// The folder relative names are resolved against.
    pub base: PathBuf,
}

impl Files for Disk {
    fn open(&self, name: &str, _file: &str, _field: &str) -> Result<Opened> {
        open_path(&self.base.join(name))
    }
}

/// The files inside one folder, read-only: a name that leads outside it (`..`, an absolute path
/// elsewhere, a symlink to elsewhere) is refused, naming the problem's file and field.
///
/// Names are resolved against the folder; an absolute name is allowed if it lies inside. Labels
/// are the names as written, so that no error shows where the folder is. The check resolves
/// symlinks when the file is opened: the folder must not change under a reader meanwhile (it
/// should not be writable by those who send problems).
///
/// ```
/// use ksurv::maps::files::{Files, Within};
/// let dir = std::env::temp_dir().join(format!("ksurv-within-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// std::fs::write(dir.join("a.map"), "type octile\nheight 1\nwidth 1\nmap\n.\n").unwrap();
/// let within = Within::new(&dir).unwrap();
/// assert_eq!(within.open("a.map", "request", "map.movingai").unwrap().label, "a.map");
/// let e = within.open("../x.map", "request", "map.movingai").unwrap_err();
/// assert_eq!(
///     e.to_string(),
///     "request: map.movingai: `../x.map` is outside the folder this problem may read"
/// );
/// std::fs::remove_dir_all(&dir).unwrap();
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Within {
    root: PathBuf,
}

impl Within {
    /// The files inside `root` (canonicalised: an error if it does not exist or is no folder).
    pub fn new(root: impl AsRef<Path>) -> Result<Within> {
        let given = root.as_ref();
        let label = given.display().to_string();
        let root = std::fs::canonicalize(given).map_err(|e| Error::io(&label, e))?;
        if !root.is_dir() {
            return Err(Error::input(&label, "", "is not a folder"));
        }
        Ok(Within { root })
    }

    /// The canonical folder.
    pub fn root(&self) -> &Path {
        &self.root
    }
}

impl Files for Within {
    fn open(&self, name: &str, file: &str, field: &str) -> Result<Opened> {
        let outside = || {
            Error::input(
                file,
                field,
                format!(
                    "`{}` is outside the folder this problem may read",
                    excerpt(name)
                ),
            )
        };
        // Refused before the file system is asked, so that nothing outside is probed.
        let joined = self.root.join(name);
        if !lexically_normal(&joined).starts_with(&self.root) {
            return Err(outside());
        }
        let real = std::fs::canonicalize(&joined).map_err(|e| {
            Error::input(file, field, format!("cannot read `{}`: {e}", excerpt(name)))
        })?;
        if !real.starts_with(&self.root) {
            return Err(outside());
        }
        open_path_as(&real, name.to_string())
    }
}

/// `path` with `.` dropped and each `..` removing the component before it, without asking the
/// file system (so a symlink followed by `..` is not resolved: the canonical path is checked
/// too).
fn lexically_normal(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

/// No files at all: every name is refused, naming the problem's file and field. For problems
/// that must give their data inline (a `grid` or `graph` map, traps listed in the file).
///
/// ```
/// use ksurv::maps::files::{Files, NoFiles};
/// let e = NoFiles.open("a.map", "request", "map.movingai").unwrap_err();
/// assert_eq!(
///     e.to_string(),
///     "request: map.movingai: names the file `a.map`, but this problem may read no files (give the data inline)"
/// );
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NoFiles;

impl Files for NoFiles {
    fn open(&self, name: &str, file: &str, field: &str) -> Result<Opened> {
        Err(Error::input(
            file,
            field,
            format!(
                "names the file `{}`, but this problem may read no files (give the data inline)",
                excerpt(name)
            ),
        ))
    }
}

/// `e` as an error of `field` of `file`, unless it already is one (a refusal by a [`Files`]).
pub(crate) fn in_field(e: Error, file: &str, field: &str) -> Error {
    let prefix = Error::input(file, field, "").to_string();
    let text = e.to_string();
    if text.starts_with(&prefix) {
        e
    } else {
        Error::input(file, field, text)
    }
}

/// The name of a file that a file called `name` refers to as `other`: `other` in `name`'s
/// folder, or `other` itself when it is absolute.
///
/// ```
/// use ksurv::maps::files::sibling;
/// assert_eq!(sibling("maps/a.yaml", "a.pgm"), "maps/a.pgm");
/// assert_eq!(sibling("a.yaml", "a.pgm"), "a.pgm");
/// assert_eq!(sibling("maps/a.yaml", "/srv/a.pgm"), "/srv/a.pgm");
/// ```
pub fn sibling(name: &str, other: &str) -> String {
    if Path::new(other).is_absolute() {
        return other.to_string();
    }
    match Path::new(name).parent() {
        Some(dir) => dir.join(other).to_string_lossy().into_owned(),
        None => other.to_string(),
    }
}

/// Opens an input file, refusing what is no file or could wait forever: a directory, a socket,
/// a block device and a named pipe (FIFO), which blocks until some writer opens it. Pipes are
/// read only through the process's own descriptors (`/dev/stdin`, `/dev/fd/N`,
/// `/proc/self/fd/N`), which are already open. Regular files and character devices are read,
/// through `Limited` or [`read_limited`](super::read_limited), never past their limit.
pub fn open_input(path: &Path) -> Result<std::fs::File> {
    open_file(path, &path.display().to_string())
}

/// [`open_input`], with errors labelled `label`.
fn open_file(path: &Path, label: &str) -> Result<std::fs::File> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(label, e))?;
    let kind = meta.file_type();
    if kind.is_dir() {
        return Err(Error::input(label, "", IS_A_DIRECTORY));
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let shown = path.to_string_lossy();
        let own = ["/dev/stdin", "/dev/fd/", "/proc/self/fd/"]
            .iter()
            .any(|p| shown.starts_with(p));
        if kind.is_fifo() && !own {
            return Err(Error::input(
                label,
                "",
                "not a regular file: a named pipe (FIFO), which could wait forever for a writer (pipe it into /dev/stdin instead)",
            ));
        }
        if kind.is_socket() || kind.is_block_device() {
            return Err(Error::input(label, "", "not a regular file"));
        }
    }
    std::fs::File::open(path).map_err(|e| Error::io(label, e))
}

/// What [`open_input`] says of a directory.
pub(crate) const IS_A_DIRECTORY: &str = "is a directory, not a file";

/// [`open_input`] as an [`Opened`] labelled by the path.
pub(crate) fn open_path(path: &Path) -> Result<Opened> {
    open_path_as(path, path.display().to_string())
}

/// [`open_input`] as an [`Opened`] labelled `label`.
pub(crate) fn open_path_as(path: &Path, label: String) -> Result<Opened> {
    let file = open_file(path, &label)?;
    let len = file.metadata().ok().map(|m| m.len());
    Ok(Opened {
        reader: Box::new(file),
        label,
        len,
    })
}
