//! The identified robot file: the input description with its inertial and friction values
//! replaced by the identified ones, which `generate` and `report` then read like any robot
//! file.
//!
//! The input's `[[links]]`, `[friction]` and `[base_parameters]` go; a new
//! `[base_parameters]` holds every identified value by name (the base parameters, then
//! `FVj`, `FSj`, `OFFj`). For a URDF robot the URDF still gives the chain, and
//! `[base_parameters]` replaces its inertials and `<dynamics>`; the URDF's path is rewritten
//! relative to the new file. Everything else (geometry, boxes, gravity) is kept as it was,
//! in the input's order; comments are not (the file is written anew by the TOML serializer),
//! and a header comment says where the values come from. The text is loaded back before it
//! is returned, so a file that `identify` writes always loads.

use std::path::{Component, Path, PathBuf};

use crate::error::Error;
use crate::robot;

/// `to` as a path relative to the folder `from` (both made absolute first); `to` itself when
/// either cannot be resolved.
fn relative_path(to: &Path, from: &Path) -> PathBuf {
    let (Ok(to_abs), Ok(from_abs)) = (to.canonicalize(), from.canonicalize()) else {
        return to.to_path_buf();
    };
    let (a, b): (Vec<Component>, Vec<Component>) = (
        to_abs.components().collect(),
        from_abs.components().collect(),
    );
    let common = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let mut out = PathBuf::new();
    for _ in common..b.len() {
        out.push("..");
    }
    for c in &a[common..] {
        out.push(c);
    }
    out
}

/// The folder of `file` (`.` for a bare file name).
fn folder(file: &Path) -> &Path {
    match file.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// The robot file `text` (read from `input`) with `values` of the parameters `names` as
/// its `[base_parameters]`, to be written at `output` (see the module's doc). `header` is
/// written as comment lines at the top.
pub fn identified_robot_file(
    text: &str,
    input: &Path,
    output: &Path,
    names: &[String],
    values: &[f64],
    header: &str,
) -> Result<String, Error> {
    let mut table: toml::Table = toml::from_str(text).map_err(|e| Error::Input {
        file: input.to_path_buf(),
        field: "(file)".into(),
        reason: format!("not TOML: {e}"),
    })?;
    for key in ["links", "friction", "base_parameters"] {
        table.remove(key);
    }
    if let Some(toml::Value::Table(urdf)) = table.get_mut("urdf") {
        if let Some(toml::Value::String(file)) = urdf.get("file") {
            let urdf_path = folder(input).join(file);
            let rel = relative_path(&urdf_path, folder(output));
            urdf.insert(
                "file".into(),
                toml::Value::String(rel.to_string_lossy().into_owned()),
            );
        }
    }
    let mut base = toml::Table::new();
    for (name, &v) in names.iter().zip(values) {
        if !v.is_finite() {
            return Err(Error::input(
                output,
                format!("base_parameters.{name}"),
                format!("the identified value {v} is not finite"),
            ));
        }
        base.insert(name.clone(), toml::Value::Float(v));
    }
    table.insert("base_parameters".into(), toml::Value::Table(base));
    let body =
        toml::to_string(&table).map_err(|e| Error::input(output, "(file)", e.to_string()))?;
    let mut out = String::new();
    for line in header.lines() {
        out.push_str("# ");
        out.push_str(line);
        out.push('\n');
    }
    out.push('\n');
    out.push_str(&body);
    // what identify writes must load: checked here, before anything is written
    robot::parse_str(&out, output)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dh_robot_file_gets_the_identified_values_and_loads() {
        let input = Path::new("../robots/puma560.toml");
        let text = std::fs::read_to_string(input).expect("robot file");
        let (robot, base) = crate::pipeline::load_base_model(input).expect("loads");
        let cols = crate::emit::regressor::Columns::of(&base);
        let values: Vec<f64> = cols.values.iter().map(|v| v * 1.25 + 0.5).collect();
        let out = Path::new("../robots/puma560_identified.toml");
        let written =
            identified_robot_file(&text, input, out, &cols.names, &values, "identified").unwrap();
        assert!(written.starts_with("# identified\n"));
        let again = robot::parse_str(&written, out).expect("loads");
        assert_eq!(again.frames.len(), robot.frames.len());
        let base_again = crate::pipeline::derive_base_model(&again).expect("base model");
        let cols_again = crate::emit::regressor::Columns::of(&base_again);
        assert_eq!(cols_again.names, cols.names);
        assert_eq!(cols_again.values, values, "values read back");
    }

    #[test]
    fn urdf_robot_file_keeps_its_urdf_relative_to_the_new_place() {
        let input = Path::new("../robots/ur5.toml");
        let text = std::fs::read_to_string(input).expect("robot file");
        let (_, base) = crate::pipeline::load_base_model(input).expect("loads");
        let cols = crate::emit::regressor::Columns::of(&base);
        let values: Vec<f64> = cols.values.iter().map(|v| v * 0.5).collect();
        let out = Path::new("tests/data/ur5_identified.toml");
        let written =
            identified_robot_file(&text, input, out, &cols.names, &values, "identified").unwrap();
        assert!(written.contains("../../../robots/ur5.urdf"), "{written}");
        let again = robot::parse_str(&written, out).expect("loads");
        let base_again = crate::pipeline::derive_base_model(&again).expect("base model");
        assert_eq!(
            crate::emit::regressor::Columns::of(&base_again).values,
            values
        );
    }
}
