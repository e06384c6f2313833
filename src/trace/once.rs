//! Which notes this process has logged already: `illum bench` and `compare` render one scene
//! many times, and a note about it (a material scaled to conserve energy, a texture the tracer
//! does not draw) is worth saying loudly once.

/// True the first time this process sees `message`.
pub(super) fn first_time(message: &str) -> bool {
    static SEEN: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());
    let mut seen = SEEN.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if seen.iter().any(|m| m == message) {
        return false;
    }
    seen.push(message.to_string());
    true
}
