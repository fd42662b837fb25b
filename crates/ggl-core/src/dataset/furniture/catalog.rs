//! The catalog of a Sweet Home 3D furniture library: `PluginFurnitureCatalog.properties`, a Java
//! properties file (ISO 8859-1 with `\uXXXX` escapes) whose keys end in `#<n>` per model.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// The file name of a library's catalog.
pub const CATALOG_FILE: &str = "PluginFurnitureCatalog.properties";

/// One model of a catalog.
#[derive(Clone, Debug, PartialEq)]
pub struct CatalogEntry {
    /// The catalog's identifier of the model (`id#n`), e.g. `Scopia#chair1`.
    pub id: String,
    /// Its English name (`name#n`).
    pub name: String,
    /// The catalog's room category (`category#n`), e.g. `Living room`.
    pub category: String,
    /// The model file, relative to the library's root (`model#n` without its leading `/`).
    pub model: PathBuf,
    /// Who made the model (`creator#n`).
    pub creator: String,
    /// Whether the model is a door or a window (`doorOrWindow#n`).
    pub door_or_window: bool,
    /// The row-major 3x3 rotation that turns the model upright (`modelRotation#n`), if any.
    pub rotation: Option<[f32; 9]>,
}

/// A library's catalog: its licence and its models.
#[derive(Clone, Debug, PartialEq)]
pub struct Catalog {
    /// The folder the library was unpacked into.
    pub root: PathBuf,
    /// The library's name (`name`), e.g. `Scopia catalog`.
    pub name: String,
    /// The licence the library states (`license`).
    pub license: String,
    /// The models, in catalog order.
    pub entries: Vec<CatalogEntry>,
}

impl Catalog {
    /// Read the catalog of the library unpacked into `root`.
    pub fn read(root: &Path) -> Result<Catalog> {
        let path = root.join(CATALOG_FILE);
        let bytes = std::fs::read(&path).map_err(|e| Error::io(&path, e))?;
        let props = parse_properties(&bytes);
        let mut by_index: BTreeMap<u32, BTreeMap<&str, &str>> = BTreeMap::new();
        for (key, value) in &props {
            if let Some((name, n)) = key.rsplit_once('#')
                && let Ok(n) = n.parse::<u32>()
            {
                by_index.entry(n).or_default().insert(name, value);
            }
        }
        let global = |k: &str| {
            props
                .iter()
                .find(|(key, _)| key == k)
                .map(|(_, v)| v.clone())
                .unwrap_or_default()
        };
        let mut entries = Vec::new();
        for (n, fields) in &by_index {
            let get = |k: &str| fields.get(k).map(|v| v.trim().to_string());
            let Some(model) = get("model") else { continue };
            let rotation = match get("modelRotation") {
                None => None,
                Some(text) => Some(parse_rotation(&text).ok_or_else(|| {
                    Error::format(&path, format!("modelRotation#{n} is not 9 numbers: {text}"))
                })?),
            };
            entries.push(CatalogEntry {
                id: get("id").unwrap_or_else(|| format!("#{n}")),
                name: get("name").unwrap_or_default(),
                category: get("category").unwrap_or_default(),
                model: PathBuf::from(model.trim_start_matches('/')),
                creator: get("creator").unwrap_or_default(),
                door_or_window: get("doorOrWindow").as_deref() == Some("true"),
                rotation,
            });
        }
        if entries.is_empty() {
            return Err(Error::format(&path, "the catalog lists no models"));
        }
        Ok(Catalog {
            root: root.to_path_buf(),
            name: global("name"),
            license: global("license"),
            entries,
        })
    }
}

fn parse_rotation(text: &str) -> Option<[f32; 9]> {
    let v: Vec<f32> = text
        .split_whitespace()
        .map(|t| t.parse::<f32>().ok().filter(|x| x.is_finite()))
        .collect::<Option<_>>()?;
    v.try_into().ok()
}

/// Key-value pairs of a Java properties file, in file order: `#` and `!` comments, `=`, `:` or
/// white space between key and value, lines continued by a trailing backslash, and the escapes
/// `\uXXXX`, `\t`, `\n`, `\r`, `\f` and `\<char>`. Bytes are ISO 8859-1.
fn parse_properties(bytes: &[u8]) -> Vec<(String, String)> {
    let text: String = bytes.iter().map(|&b| b as char).collect();
    let mut logical = Vec::new();
    let mut current = String::new();
    for line in text.lines() {
        let line = line.trim_start();
        if current.is_empty() && (line.starts_with('#') || line.starts_with('!')) {
            continue;
        }
        // A line ends in a continuation when it ends in an odd number of backslashes.
        let trailing = line.chars().rev().take_while(|&c| c == '\\').count();
        if trailing % 2 == 1 {
            current.push_str(&line[..line.len() - 1]);
            continue;
        }
        current.push_str(line);
        if !current.is_empty() {
            logical.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        logical.push(current);
    }
    logical.iter().map(|l| split_pair(l)).collect()
}

fn split_pair(line: &str) -> (String, String) {
    let chars: Vec<char> = line.chars().collect();
    let mut i = 0;
    let mut key_end = chars.len();
    while i < chars.len() {
        match chars[i] {
            '\\' => i += 2,
            '=' | ':' | ' ' | '\t' => {
                key_end = i;
                break;
            }
            _ => i += 1,
        }
    }
    let key: String = chars[..key_end.min(chars.len())].iter().collect();
    let mut j = key_end.min(chars.len());
    while j < chars.len() && (chars[j] == ' ' || chars[j] == '\t') {
        j += 1;
    }
    if j < chars.len() && (chars[j] == '=' || chars[j] == ':') {
        j += 1;
    }
    while j < chars.len() && (chars[j] == ' ' || chars[j] == '\t') {
        j += 1;
    }
    let value: String = chars[j..].iter().collect();
    (unescape(&key), unescape(&value))
}

fn unescape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut it = s.chars().peekable();
    while let Some(c) = it.next() {
        if c != '\\' {
            out.push(c);
            continue;
        }
        match it.next() {
            Some('u') => {
                let hex: String = it.by_ref().take(4).collect();
                match u32::from_str_radix(&hex, 16).ok().and_then(char::from_u32) {
                    Some(ch) => out.push(ch),
                    None => out.push(char::REPLACEMENT_CHARACTER),
                }
            }
            Some('t') => out.push('\t'),
            Some('n') => out.push('\n'),
            Some('r') => out.push('\r'),
            Some('f') => out.push('\u{c}'),
            Some(other) => out.push(other),
            None => {}
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn properties_escapes_and_continuations() {
        let text = b"# comment\n! other\nname=Caf\\u00e9 chair\nmulti = one \\\n   two\nlatin:\xe9t\xe9\nkey\\=with\\ space=v\n";
        let p = parse_properties(text);
        assert_eq!(
            p,
            vec![
                ("name".into(), "Caf\u{e9} chair".into()),
                ("multi".into(), "one two".into()),
                ("latin".into(), "\u{e9}t\u{e9}".into()),
                ("key=with space".into(), "v".into()),
            ]
        );
    }
}
