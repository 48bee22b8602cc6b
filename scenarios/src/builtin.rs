//! The built-in scenarios, loaded by name (their texts, compiled in, are in `texts.rs`).

use crate::error::LoadError;
use crate::file::{Definition, Origin, check_unique, parse};
pub use crate::texts::{builtin_names, builtin_text};

/// Loads a built-in scenario by name.
pub fn builtin(name: &str) -> Result<Definition, LoadError> {
    let text = builtin_text(name).ok_or_else(|| LoadError::Unknown {
        name: name.to_string(),
        available: builtin_names().join(", "),
    })?;
    let def = parse(text, &format!("builtin:{name}"), &Origin::Builtin)?;
    if def.scenario.name != name {
        return Err(LoadError::Invalid {
            file: format!("builtin:{name}"),
            message: format!(
                "name = \"{}\" does not match the built-in's name",
                def.scenario.name
            ),
        });
    }
    Ok(def)
}

/// Every built-in scenario, checked for unique names.
pub fn all_builtin() -> Result<Vec<Definition>, LoadError> {
    let defs = builtin_names()
        .into_iter()
        .map(builtin)
        .collect::<Result<Vec<_>, _>>()?;
    check_unique(&defs)?;
    Ok(defs)
}
