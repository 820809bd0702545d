//! Reading a scenario: the file's text (capped, UTF-8 checked), its TOML, the `--set`
//! overrides, the typed schema, then every range and geometry check.

use std::path::{Path, PathBuf};

use super::schema::Scenario;
use super::{apply_override, limits, shape, validate};
use crate::error::InputError;

impl Scenario {
    /// Reads, overrides and validates a scenario file. Errors name the file and the field.
    pub fn load(path: &Path, overrides: &[String]) -> Result<Scenario, InputError> {
        let text = read_capped(path)?;
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned());
        Self::from_toml_str(&text, path, stem.as_deref(), overrides)
    }

    /// Parses scenario text; `origin` names it in messages, `default_name` fills `name`.
    pub fn from_toml_str(
        text: &str,
        origin: &Path,
        default_name: Option<&str>,
        overrides: &[String],
    ) -> Result<Scenario, InputError> {
        let file = origin.to_path_buf();
        let schema_error =
            |e: serde_path_to_error::Error<toml::de::Error>, source: &str| InputError::Schema {
                path: file.clone(),
                field: field_of(&e.path().to_string(), &e.inner().to_string()),
                message: crate::util::cap_lines(&format!("{}{source}", e.inner().to_string().trim_end())),
            };
        if text.len() as u64 > limits::MAX_SCENARIO_BYTES {
            return Err(too_large(&file));
        }
        let mut table: toml::Table = toml::from_str(text).map_err(|e| InputError::Parse {
            path: file.clone(),
            message: crate::util::cap_lines(&e.to_string()),
        })?;
        // Tables given as arrays (`run = [0.005, 10.0]`) would be read field by field in order
        // by serde: refuse them before the typed pass accepts them.
        shape::check(&table).map_err(|p| InputError::Invalid { path: file.clone(), problems: vec![p] })?;
        // A typed pass over the file itself, so that messages point at its lines.
        serde_path_to_error::deserialize::<_, Scenario>(toml::Deserializer::new(text))
            .map_err(|e| schema_error(e, ""))?;
        for item in overrides {
            apply_override(&mut table, item).map_err(|message| InputError::Override {
                path: file.clone(),
                item: crate::util::cap_lines(item),
                message: crate::util::cap_lines(&message),
            })?;
        }
        shape::check(&table).map_err(|mut p| {
            p.message.push_str(" (after the --set overrides)");
            InputError::Invalid { path: file.clone(), problems: vec![p] }
        })?;
        let named_from_file = !table.contains_key("name") && default_name.is_some();
        if let (true, Some(name)) = (named_from_file, default_name) {
            table.insert("name".into(), toml::Value::String(name.into()));
        }
        let mut scenario: Scenario = serde_path_to_error::deserialize(table)
            .map_err(|e| schema_error(e, " (after the --set overrides)"))?;
        scenario.origin = file.clone();
        scenario.validate(&file).map_err(|e| if named_from_file { name_from_file(e, &file) } else { e })?;
        Ok(scenario)
    }

    /// Checks ranges and geometry; every problem found is reported, not only the first.
    pub fn validate(&self, file: &Path) -> Result<(), InputError> {
        let problems = validate::problems(self);
        if problems.is_empty() {
            Ok(())
        } else {
            Err(InputError::Invalid { path: file.to_path_buf(), problems })
        }
    }
}

/// The scenario file's text, read with a cap of `limits::MAX_SCENARIO_BYTES` through the one
/// bounded reader (`io::read`: a FIFO or `/dev/zero` is refused at once), as UTF-8 with the
/// first bad byte located.
fn read_capped(path: &Path) -> Result<String, InputError> {
    let io = |e: std::io::Error| InputError::Io { path: path.to_path_buf(), message: e.to_string() };
    let bytes = crate::io::read::read_bytes(path, limits::MAX_SCENARIO_BYTES).map_err(io)?;
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let before = &e.as_bytes()[..at];
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let column = at - before.iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1) + 1;
        InputError::Parse {
            path: path.to_path_buf(),
            message: format!(
                "not UTF-8 text: invalid byte 0x{:02x} at byte {at} (line {line}, column {column})",
                e.as_bytes()[at]
            ),
        }
    })
}

/// A refused `name` that the file name gave (no `name` in the file): the message says so and
/// how to give one.
fn name_from_file(mut e: InputError, file: &Path) -> InputError {
    if let InputError::Invalid { problems, .. } = &mut e {
        for p in problems.iter_mut().filter(|p| p.field == "name") {
            p.message.push_str(&format!(
                " (the scenario has no `name`, so it was taken from the file name {:?}: add `name = \"...\"` \
                 to the file or pass --set name=...)",
                file.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
            ));
        }
    }
    e
}

fn too_large(path: &Path) -> InputError {
    InputError::Io {
        path: path.to_path_buf(),
        message: format!(
            "larger than {} bytes (the limit of a scenario file): not a scenario",
            limits::MAX_SCENARIO_BYTES
        ),
    }
}

/// Where a run folder goes by default: `runs/<name>/`, or `runs/<name>-2/`, ... when taken.
pub fn default_run_dir(name: &str) -> PathBuf {
    let base = PathBuf::from("runs");
    let first = base.join(name);
    if !first.exists() {
        return first;
    }
    (2..)
        .map(|k| base.join(format!("{name}-{k}")))
        .find(|p| !p.exists())
        .expect("an unused folder name exists")
}

/// The field an error names: serde's path, and for an unknown key inside a table read as a
/// whole (`[gel]` with its terms' keys, `[output]`, `[friction]`) the key itself, which the
/// path stops short of.
fn field_of(path: &str, message: &str) -> String {
    // A table read whole (`[gel]` with its plug-ins' keys) names the key inside its message:
    // "invalid type: ..., expected f64\nin `gravity`".
    let inner = message.lines().find_map(|l| l.strip_prefix("in `")?.strip_suffix('`'));
    if let Some(key) = inner.filter(|k| !k.contains('.') && !path.is_empty() && !path.ends_with(k)) {
        return format!("{path}.{key}");
    }
    let unknown = message.split("unknown field `").nth(1).and_then(|rest| rest.split('`').next());
    match unknown {
        Some(key) if !path.ends_with(key) => {
            if path.is_empty() || path == "." {
                key.to_string()
            } else {
                format!("{path}.{key}")
            }
        }
        _ => path.to_string(),
    }
}
