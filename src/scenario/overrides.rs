//! `--set KEY=VALUE` overrides applied to a parsed scenario table before the typed pass.

/// Sets the dotted `key` of `table` to `value`, parsed as one TOML value (bare words are
/// strings). One `KEY=VALUE` per `--set`: the value is a single one-line TOML value, so
/// trailing TOML (`500\n[foo]`) is refused, and so is a bare word with `=` in it.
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
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts.pop().expect("split yields at least one part");
    let mut node = table;
    for part in parts {
        let entry = node.entry(part.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        node = entry
            .as_table_mut()
            .ok_or_else(|| format!("`{part}` is a value, not a table, so `{key}` cannot be set"))?;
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
}
