//! Mesh URIs → file paths: `package://`, `file://` and plain paths, as ROS tools resolve them.

use std::collections::BTreeMap;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};

/// Where `package://` URIs are looked for besides the explicit package map: the values of
/// `AMENT_PREFIX_PATH` (ROS 2) and `ROS_PACKAGE_PATH` (ROS 1), split into directories.
///
/// [`SearchEnv::from_process`] reads the process environment; tests build one by hand so they
/// need not change the environment of a multi-threaded test binary.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SearchEnv {
    /// Install prefixes; `package://pkg/rest` is looked for at `<prefix>/share/pkg/rest`.
    pub ament_prefix_path: Vec<PathBuf>,
    /// Package directories or their parents; `package://pkg/rest` is looked for at
    /// `<dir>/pkg/rest`, and at `<dir>/rest` where `dir`'s last component is `pkg`.
    pub ros_package_path: Vec<PathBuf>,
}

impl SearchEnv {
    /// The search path from `AMENT_PREFIX_PATH` and `ROS_PACKAGE_PATH` of this process.
    pub fn from_process() -> SearchEnv {
        SearchEnv::from_vars(
            std::env::var_os("AMENT_PREFIX_PATH").as_deref(),
            std::env::var_os("ROS_PACKAGE_PATH").as_deref(),
        )
    }

    /// The search path from the two variables' values (`:`-separated on Unix; unset or empty
    /// entries are skipped).
    pub fn from_vars(ament_prefix_path: Option<&OsStr>, ros_package_path: Option<&OsStr>) -> Self {
        let split = |v: Option<&OsStr>| -> Vec<PathBuf> {
            v.map(|v| {
                std::env::split_paths(v)
                    .filter(|p| !p.as_os_str().is_empty())
                    .collect()
            })
            .unwrap_or_default()
        };
        SearchEnv {
            ament_prefix_path: split(ament_prefix_path),
            ros_package_path: split(ros_package_path),
        }
    }
}

/// Why a URI gave no file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ResolveError {
    /// Well-formed, but no candidate exists; every candidate, in search order.
    NotFound { searched: Vec<PathBuf> },
    /// The URI cannot name a local file (unknown scheme, empty package name, ...).
    Invalid { reason: String },
}

/// The candidate files a URI may name, in search order (the first that exists wins).
///
/// - `package://pkg/rest`: `package_map[pkg]/rest`, then `<prefix>/share/pkg/rest` for each
///   `AMENT_PREFIX_PATH` prefix, then `<dir>/pkg/rest` and (where `dir` ends in `pkg`)
///   `<dir>/rest` for each `ROS_PACKAGE_PATH` directory;
/// - `file:///abs/path` (or `file://localhost/abs/path`): that path; `file://rel/path`
///   (not standard, but common) is taken relative to `base_dir`;
/// - a plain path: as is when absolute, else relative to `base_dir` (the URDF's directory).
///
/// Percent escapes (`%20`) in `package://` and `file://` URIs are decoded.
pub fn candidates(
    uri: &str,
    base_dir: &Path,
    package_map: &BTreeMap<String, PathBuf>,
    env: &SearchEnv,
) -> Result<Vec<PathBuf>, ResolveError> {
    if let Some(rest) = uri.strip_prefix("package://") {
        let rest = percent_decode(rest);
        let (pkg, rel) = rest.split_once('/').unwrap_or((rest.as_str(), ""));
        if pkg.is_empty() {
            return Err(ResolveError::Invalid {
                reason: "empty package name".into(),
            });
        }
        if rel.is_empty() {
            return Err(ResolveError::Invalid {
                reason: "no file after the package name".into(),
            });
        }
        let mut out = Vec::new();
        if let Some(dir) = package_map.get(pkg) {
            out.push(dir.join(rel));
        }
        for prefix in &env.ament_prefix_path {
            out.push(prefix.join("share").join(pkg).join(rel));
        }
        for dir in &env.ros_package_path {
            out.push(dir.join(pkg).join(rel));
            if dir.file_name() == Some(OsStr::new(pkg)) {
                out.push(dir.join(rel));
            }
        }
        if out.is_empty() {
            return Err(ResolveError::NotFound { searched: out });
        }
        return Ok(out);
    }
    if let Some(rest) = uri.strip_prefix("file://") {
        let rest = percent_decode(rest.strip_prefix("localhost").unwrap_or(rest));
        return Ok(vec![base_dir.join(rest)]); // join keeps an absolute `rest` as is
    }
    if let Some((scheme, _)) = uri.split_once("://") {
        return Err(ResolveError::Invalid {
            reason: format!(
                "unsupported URI scheme '{scheme}://' (use package://, file:// or a path)"
            ),
        });
    }
    if uri.is_empty() {
        return Err(ResolveError::Invalid {
            reason: "empty file name".into(),
        });
    }
    Ok(vec![base_dir.join(uri)])
}

/// Resolves `uri` to the first candidate file that exists (see [`candidates`]).
pub fn resolve(
    uri: &str,
    base_dir: &Path,
    package_map: &BTreeMap<String, PathBuf>,
    env: &SearchEnv,
) -> Result<PathBuf, ResolveError> {
    let searched = candidates(uri, base_dir, package_map, env)?;
    match searched.iter().find(|p| p.is_file()) {
        Some(p) => Ok(p.clone()),
        None => Err(ResolveError::NotFound { searched }),
    }
}

/// Decodes `%XX` escapes; a malformed escape is kept as written.
fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = |b: u8| (b as char).to_digit(16);
            if let (Some(hi), Some(lo)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push((hi * 16 + lo) as u8);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8(out).unwrap_or_else(|_| s.to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_escapes_decode() {
        assert_eq!(percent_decode("a%20b"), "a b");
        assert_eq!(percent_decode("a%2"), "a%2");
        assert_eq!(percent_decode("%zz%41"), "%zzA");
    }

    #[test]
    fn package_candidates_in_order() {
        let mut map = BTreeMap::new();
        map.insert("p".to_owned(), PathBuf::from("/m"));
        let env = SearchEnv::from_vars(Some(OsStr::new("/a::/b")), Some(OsStr::new("/src/p:/ws")));
        let c = candidates("package://p/x/m.stl", Path::new("/u"), &map, &env).unwrap();
        let want: Vec<PathBuf> = [
            "/m/x/m.stl",
            "/a/share/p/x/m.stl",
            "/b/share/p/x/m.stl",
            "/src/p/p/x/m.stl",
            "/src/p/x/m.stl",
            "/ws/p/x/m.stl",
        ]
        .iter()
        .map(PathBuf::from)
        .collect();
        assert_eq!(c, want);
    }

    #[test]
    fn file_and_plain_paths() {
        let (map, env) = (BTreeMap::new(), SearchEnv::default());
        let c = |u| candidates(u, Path::new("/u/d"), &map, &env).unwrap();
        assert_eq!(c("file:///abs/m.stl"), vec![PathBuf::from("/abs/m.stl")]);
        assert_eq!(
            c("file://localhost/abs/m.stl"),
            vec![PathBuf::from("/abs/m.stl")]
        );
        assert_eq!(c("meshes/m.stl"), vec![PathBuf::from("/u/d/meshes/m.stl")]);
        assert_eq!(c("/abs/m.stl"), vec![PathBuf::from("/abs/m.stl")]);
        assert!(matches!(
            candidates("http://x/m.stl", Path::new("/"), &map, &env),
            Err(ResolveError::Invalid { .. })
        ));
    }
}
