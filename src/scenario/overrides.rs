//! `--set KEY=VALUE` overrides applied to a parsed scenario table before the typed pass.

/// Sets the dotted `key` of `table` to `value`, parsed as one TOML value (bare words are
/// strings). One `KEY=VALUE` per `--set`: the value is a single one-line TOML value, so
/// trailing TOML (`500\n[foo]`) is refused, and so is a bare word with `=` in it. A number
/// after a list of tables names its entry from 0 (`bodies.1.angle=45`,
/// `cylinders.list.0.x=30`): an entry the list lacks is refused, not made.
pub fn apply_override(table: &mut toml::Table, item: &str) -> Result<(), String> {
    let (key, raw) =
        item.split_once('=').ok_or_else(|| "expected KEY=VALUE, e.g. gel.stiffness=500".to_string())?;
    let key = key.trim();
    let raw = raw.trim();
    if key.is_empty() || key.split('.').any(|p| p.trim().is_empty()) {
        return Err(format!("`{key}` is not a dotted key such as run.duration"));
    }
    if let Some(bad) = key.chars().find(|c| !(c.is_ascii_alphanumeric() || "._-".contains(*c))) {
        return Err(format!("`{key}` has the character {bad:?}: a key is words joined by dots"));
    }
    let value = parse_value(raw)?;
    let parts: Vec<&str> = key.split('.').collect();
    let (last, path) = parts.split_last().expect("split yields at least one part");
    let node = entry_table(table, path, key)?;
    let last = *last;
    if node.get(last).is_some_and(toml::Value::is_array) && key_names_entries(node, last) {
        return Err(format!(
            "`{key}` is a list of tables: set an entry's keys one by one (--set {key}.0.KEY=VALUE)"
        ));
    }
    if node.get(last).is_some_and(toml::Value::is_table) && !value.is_table() {
        return Err(format!(
            "`{key}` is a table: set its keys one by one (--set {key}.KEY=VALUE), not a {}",
            value.type_str()
        ));
    }
    node.insert(last.to_string(), value);
    Ok(())
}

/// The table `path` names inside `table`, tables made where missing; a number after a list of
/// tables names its entry, which must exist.
fn entry_table<'t>(
    table: &'t mut toml::Table,
    path: &[&str],
    key: &str,
) -> Result<&'t mut toml::Table, String> {
    let last = key.rsplit('.').next().unwrap_or(key);
    let mut node = table;
    let mut k = 0;
    while k < path.len() {
        let part = path[k];
        let entry = node.entry(part.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        if let toml::Value::Array(list) = entry {
            let index = path.get(k + 1).copied().unwrap_or(last);
            let (n, named) = (list.len(), format!("`{part}` is a list of tables"));
            let i: usize = index.parse().map_err(|_| {
                format!("{named}: name an entry by its number from 0, as {part}.0.{index}, so `{key}` cannot be set")
            })?;
            if k + 1 == path.len() {
                return Err(format!("{named}: set an entry's keys one by one (--set {key}.KEY=VALUE)"));
            }
            node = list
                .get_mut(i)
                .ok_or_else(|| {
                    let entries = match n {
                        1 => "1 entry (0)".to_string(),
                        _ => format!("{n} entries (0 to {})", n as i64 - 1),
                    };
                    format!("{named} of {entries}, so `{key}` cannot be set")
                })?
                .as_table_mut()
                .ok_or_else(|| format!("`{part}.{i}` is a value, not a table, so `{key}` cannot be set"))?;
            k += 2;
            continue;
        }
        node = entry
            .as_table_mut()
            .ok_or_else(|| format!("`{part}` is a value, not a table, so `{key}` cannot be set"))?;
        k += 1;
    }
    Ok(node)
}

/// Whether `node[key]` is a list of tables (a list of numbers, such as a grid, is a value).
fn key_names_entries(node: &toml::Table, key: &str) -> bool {
    node.get(key).and_then(toml::Value::as_array).is_some_and(|a| a.iter().any(toml::Value::is_table))
}

/// One TOML value, or a bare word taken as a string (`coalesced`, `/some/path`).
fn parse_value(raw: &str) -> Result<toml::Value, String> {
    if raw.is_empty() {
        return Err("no value after `=` (write \"\" for an empty string)".into());
    }
    if raw.contains(['\n', '\r']) {
        return Err("the value spans several lines: give one TOML value on one line".into());
    }
    let probe = format!("v = {raw}");
    let error = match toml::from_str::<toml::Table>(&probe) {
        Ok(mut t) if t.len() == 1 => return Ok(t.remove("v").expect("the probe has key v")),
        Ok(_) => return Err("more than one TOML value: give one value per --set".into()),
        Err(e) => e,
    };
    let unsigned = raw.trim_start_matches(['+', '-']);
    let numeric = unsigned.starts_with(|c: char| c.is_ascii_digit())
        || unsigned.starts_with('.') && unsigned[1..].starts_with(|c: char| c.is_ascii_digit())
        || ["inf", "nan"].contains(&unsigned)
        || raw.starts_with(['+', '-']);
    if numeric {
        let digits = raw.trim_start_matches(['+', '-']).replace('_', "");
        if !digits.is_empty() && digits.chars().all(|c| c.is_ascii_digit()) {
            return Err(format!(
                "integer out of range: {raw} (integers are 64-bit, at most {}; write a float such as 1e20 \
                 where a float is meant)",
                i64::MAX
            ));
        }
        return Err(format!(
            "`{raw}` is not a number or other TOML value: {}",
            first_line(&error.to_string())
        ));
    }
    if raw.contains(['=', '"', '\'', '[', ']', '{', '}', '#']) {
        return Err(format!(
            "`{raw}` is not one TOML value: {} (quote a string that holds = \" ' [ ] {{ }} or #)",
            first_line(&error.to_string())
        ));
    }
    Ok(toml::Value::String(raw.to_string()))
}

fn first_line(message: &str) -> String {
    let lines: Vec<&str> = message.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    lines.last().copied().unwrap_or("").to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sets_nested_values_with_their_toml_types() {
        let mut t: toml::Table = toml::from_str("[gel]\nstiffness = 2000.0\n").unwrap();
        apply_override(&mut t, "gel.stiffness=500").unwrap();
        apply_override(&mut t, "run.stop_when=coalesced").unwrap();
        apply_override(&mut t, "output.frames = true").unwrap();
        assert_eq!(t["gel"]["stiffness"].as_integer(), Some(500));
        assert_eq!(t["run"]["stop_when"].as_str(), Some("coalesced"));
        assert_eq!(t["output"]["frames"].as_bool(), Some(true));
        assert!(apply_override(&mut t, "gel.stiffness").is_err());
        assert!(apply_override(&mut t, "gel..x=1").is_err());
        assert!(apply_override(&mut t, "gel.stiffness.x=1").is_err());
    }

    /// The `--set` defects of issue 10, each with its exact input.
    #[test]
    fn refuses_trailing_toml_arrays_for_tables_and_huge_integers() {
        let mut t: toml::Table = toml::from_str("[gel]\nstiffness = 2000.0\n[run]\ndt = 0.01\n").unwrap();
        let err = apply_override(&mut t, "gel.stiffness=500\n[foo]\nx=1").unwrap_err();
        assert!(err.contains("one line"), "{err}");
        assert!(apply_override(&mut t, "gel.stiffness=500 [foo]").is_err());
        let err = apply_override(&mut t, "run=[0.005,10.0]").unwrap_err();
        assert!(err.contains("`run` is a table"), "{err}");
        let err = apply_override(&mut t, "cylinders.count=99999999999999999999").unwrap_err();
        assert!(err.contains("integer out of range"), "{err}");
        assert!(apply_override(&mut t, "gel.width=1e308x").unwrap_err().contains("not a number"));
        assert!(apply_override(&mut t, "name=").is_err());
        assert!(apply_override(&mut t, "name=a=b").is_err());
        // Bare words stay strings (a name check refuses the path later, naming `name`).
        apply_override(&mut t, "name=/abs/path").unwrap();
        assert_eq!(t["name"].as_str(), Some("/abs/path"));
        assert_eq!(t["gel"]["stiffness"].as_float(), Some(2000.0), "nothing refused was applied");
    }

    /// A list of tables' entries are named by number (`[[bodies]]`, `[[cylinders.list]]`):
    /// the entry named is set and no other; a number past the list, a word where the number
    /// belongs or a whole entry is refused, naming the list, and nothing is made.
    #[test]
    fn sets_an_entry_of_a_list_of_tables_by_its_number() {
        let text = "[[bodies]]\nshape = \"rod\"\nangle = 0.0\n[[bodies]]\nshape = \"rod\"\nangle = 30.0\n\
                    [cylinders]\n[[cylinders.list]]\nx = 10.0\n";
        let mut t: toml::Table = toml::from_str(text).unwrap();
        apply_override(&mut t, "bodies.1.angle=45").unwrap();
        apply_override(&mut t, "cylinders.list.0.x=12.5").unwrap();
        apply_override(&mut t, "bodies.0.radius=1.5").unwrap();
        let bodies = t["bodies"].as_array().unwrap();
        assert_eq!((bodies[0]["angle"].as_float(), bodies[1]["angle"].as_integer()), (Some(0.0), Some(45)));
        assert_eq!(bodies[0]["radius"].as_float(), Some(1.5));
        assert_eq!(t["cylinders"]["list"][0]["x"].as_float(), Some(12.5));
        let err = apply_override(&mut t, "bodies.2.angle=1").unwrap_err();
        assert!(err.contains("list of tables of 2 entries (0 to 1)"), "{err}");
        let err = apply_override(&mut t, "bodies.angle=1").unwrap_err();
        assert!(err.contains("name an entry by its number from 0, as bodies.0.angle"), "{err}");
        assert!(apply_override(&mut t, "bodies.1=1").unwrap_err().contains("one by one"));
        assert!(apply_override(&mut t, "bodies=1").unwrap_err().contains("bodies.0.KEY=VALUE"));
        assert_eq!(t["bodies"].as_array().unwrap().len(), 2, "no entry was made");
    }
}
