//! The page, embedded in the binary: plain HTML, CSS and JavaScript (no build step), so that
//! nothing is loaded from anywhere but this server.

const INDEX: &str = include_str!("../assets/index.html");
const APP_JS: &str = include_str!("../assets/app.js");
const LOBE_JS: &str = include_str!("../assets/lobe.js");
const PLOTS_JS: &str = include_str!("../assets/plots.js");
const STYLE: &str = include_str!("../assets/style.css");
const ICON: &str = include_str!("../assets/icon.svg");

/// An asset by name: (content type, body).
pub fn get(name: &str) -> Option<(&'static str, &'static str)> {
    Some(match name {
        "index.html" => ("text/html; charset=utf-8", INDEX),
        "app.js" => ("text/javascript; charset=utf-8", APP_JS),
        "lobe.js" => ("text/javascript; charset=utf-8", LOBE_JS),
        "plots.js" => ("text/javascript; charset=utf-8", PLOTS_JS),
        "style.css" => ("text/css; charset=utf-8", STYLE),
        "icon.svg" => ("image/svg+xml", ICON),
        _ => return None,
    })
}

/// The names of every asset.
pub const NAMES: &[&str] = &["index.html", "app.js", "lobe.js", "plots.js", "style.css", "icon.svg"];
