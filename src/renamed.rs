//! Config fields that were renamed, and the old JSON keys still read for them.
//!
//! A renamed field keeps its old key as a serde `alias`, so every old file (config, checkpoint,
//! policy, result) still loads. A JSON object that is laid over or merged into another one before
//! it is parsed (the SDK's preset overrides, Python's options) is first put in the current names by
//! [`current_keys`]: the merged object would otherwise hold both keys, which serde refuses as a
//! duplicate field.

use crate::error::{Error, Result};
use serde_json::{Map, Value};

/// A config whose renamed fields are listed, `(old key, current key)`.
pub trait RenamedKeys {
    /// The renamed fields, `(old key, current key)` (the old key is also the field's serde `alias`).
    const RENAMED: &'static [(&'static str, &'static str)];
}

/// Renames the old keys of `object` (a config of type `T`, named `what` in errors) to their
/// current ones. Both names of one field at once are an error naming them.
pub fn current_keys<T: RenamedKeys>(object: &mut Map<String, Value>, what: &str) -> Result<()> {
    for &(old, new) in T::RENAMED {
        if let Some(v) = object.remove(old) {
            if object.contains_key(new) {
                return Err(Error::invalid(format!(
                    "{what}: `{old}` is the old name of `{new}`; give one of them"
                )));
            }
            object.insert(new.to_string(), v);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Demo;
    impl RenamedKeys for Demo {
        const RENAMED: &'static [(&'static str, &'static str)] = &[("old", "new")];
    }

    #[test]
    fn old_keys_take_the_current_name_and_both_at_once_are_refused() {
        let mut o = serde_json::json!({"old": 1, "other": 2});
        current_keys::<Demo>(o.as_object_mut().unwrap(), "demo").unwrap();
        assert_eq!(o, serde_json::json!({"new": 1, "other": 2}));
        let mut both = serde_json::json!({"old": 1, "new": 2});
        let e = current_keys::<Demo>(both.as_object_mut().unwrap(), "demo").unwrap_err();
        assert!(
            e.to_string().contains("`old` is the old name of `new`"),
            "{e}"
        );
    }
}
