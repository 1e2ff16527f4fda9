//! Text for caught panics: the importers (and the editor's load job) run code that must
//! not take the program down under `catch_unwind`, and report the panic as an error.

use std::any::Any;

/// The message of a panic payload, as `catch_unwind` returns it: the text given to
/// `panic!` (a `&str` or a `String`), or `"unknown panic"` for any other payload.
///
/// ```
/// let payload = std::panic::catch_unwind(|| panic!("bad {}", 1)).unwrap_err();
/// assert_eq!(riss_scene::panic_message(payload.as_ref()), "bad 1");
/// ```
pub fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(text) = payload.downcast_ref::<&str>() {
        (*text).to_owned()
    } else if let Some(text) = payload.downcast_ref::<String>() {
        text.clone()
    } else {
        "unknown panic".to_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn payloads_of_every_kind_give_text() {
        assert_eq!(panic_message(&"static text"), "static text");
        assert_eq!(panic_message(&String::from("owned text")), "owned text");
        assert_eq!(panic_message(&42_u32), "unknown panic");
    }
}
