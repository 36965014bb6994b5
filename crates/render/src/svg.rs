//! The map as SVG: the same marks as the raster map, as vector shapes, with text as text.

use std::fmt::Write;

// By `crate`, not `super`: the page's module compiles this file outside `render`.
use crate::font::Anchor;
use crate::{style, Mark, View};

/// Escapes text for XML content and attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // Control characters are not allowed in XML 1.0.
            c if (c as u32) < 0x20 && !matches!(c, '\t' | '\n' | '\r') => out.push('\u{fffd}'),
            c => out.push(c),
        }
    }
    out
}

fn hex(c: [u8; 4]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

fn num(v: f32) -> String {
    sonarmap_core::numfmt::fmt_num(f64::from(v), 2)
}

/// The map of `analysis` as an SVG document of `width` × `height` px ([`crate::export_svg`]).
/// Here, beside the writer, so that the page's module can compile the SVG export on its own
/// for size (it runs on a click): see page/lib.rs.
pub fn export(
    analysis: &sonarmap_core::analysis::Analysis,
    width: u32,
    height: u32,
    layers: crate::Layers,
    title: &str,
    description: &str,
) -> String {
    let view = crate::export_view(analysis, width, height);
    to_svg(&view, &crate::marks(analysis, &view, layers), title, description)
}

/// An SVG document of `marks` in `view`, titled `title`, with `description` (the parameters
/// and the source) as its `<desc>`.
pub fn to_svg(view: &View, marks: &[Mark], title: &str, description: &str) -> String {
    let (w, h) = (view.width, view.height);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="system-ui, sans-serif">"#
    );
    let _ = writeln!(s, "<title>{}</title>\n<desc>{}</desc>", escape(title), escape(description));
    let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="{}"/>"#, hex(style::BACKGROUND));
    for m in marks {
        match m {
            Mark::Lines { paths, colour, alpha, width } => {
                let mut d = String::new();
                for path in paths {
                    for (k, &(x, y)) in path.iter().enumerate() {
                        let _ = write!(d, "{}{} {} ", if k == 0 { "M" } else { "L" }, num(x), num(y));
                    }
                }
                let _ = writeln!(
                    s,
                    r#"<path d="{}" fill="none" stroke="{}" stroke-opacity="{}" stroke-width="{}" stroke-linecap="round"/>"#,
                    d.trim_end(),
                    hex(*colour),
                    num(*alpha),
                    num(*width)
                );
            }
            Mark::Fan { origin, rays, width } => {
                // Lines of one colour and opacity share a path, as the raster map's groups did.
                let mut groups: Vec<(([u8; 4], u32), String)> = Vec::new();
                for r in rays {
                    let key = (r.colour, r.alpha.to_bits());
                    let k = match groups.iter().position(|(g, _)| *g == key) {
                        Some(k) => k,
                        None => {
                            groups.push((key, String::new()));
                            groups.len() - 1
                        }
                    };
                    let d = &mut groups[k].1;
                    let _ = write!(d, "M{} {} L{} {} ", num(origin.0), num(origin.1), num(r.end.0), num(r.end.1));
                }
                for ((colour, alpha), d) in groups {
                    let _ = writeln!(
                        s,
                        r#"<path d="{}" fill="none" stroke="{}" stroke-opacity="{}" stroke-width="{}" stroke-linecap="round"/>"#,
                        d.trim_end(),
                        hex(colour),
                        num(f32::from_bits(alpha)),
                        num(*width)
                    );
                }
            }
            Mark::Discs { centres, radius, colour, alpha, filled, outline } => {
                let stroke = outline
                    .map_or(String::new(), |(c, w)| format!(r#" stroke="{}" stroke-width="{}""#, hex(c), num(w)));
                let fill = if *filled { hex(*colour) } else { "none".into() };
                let _ = writeln!(s, r#"<g fill="{fill}" opacity="{}"{stroke}>"#, num(*alpha));
                for &(x, y) in centres {
                    let _ = writeln!(s, r#"<circle cx="{}" cy="{}" r="{}"/>"#, num(x), num(y), num(*radius));
                }
                s.push_str("</g>\n");
            }
            Mark::Text { at, text, size, anchor, colour, alpha } => {
                let anchor = match anchor {
                    Anchor::Start => "start",
                    Anchor::Middle => "middle",
                    Anchor::End => "end",
                };
                // The raster font's size is its cap height; a typical font's cap height is ~0.7 em.
                let _ = writeln!(
                    s,
                    r#"<text x="{}" y="{}" font-size="{}" text-anchor="{anchor}" fill="{}" fill-opacity="{}">{}</text>"#,
                    num(at.0),
                    num(at.1),
                    num(size / 0.7),
                    hex(*colour),
                    num(*alpha),
                    escape(text)
                );
            }
        }
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{fit_view, marks, Layers};
    use sonarmap_core::analysis::{Analysis, Scope};
    use sonarmap_core::cluster::Params;
    use sonarmap_core::log::Log;

    #[test]
    fn escapes_markup() {
        assert_eq!(escape(r#"<a href="x">&'"#), "&lt;a href=&quot;x&quot;&gt;&amp;&apos;");
        assert_eq!(escape("a\u{1}b"), "a\u{fffd}b");
    }

    #[test]
    fn the_svg_has_the_same_marks_as_the_raster_map() {
        let log = Log::from_bytes(b"80,100\n85,100\n90,100\n95,100\n100,100\n30,50\n");
        let a = Analysis::new(&log, Scope::PerSweep, Params::default()).expect("valid");
        let view = fit_view(&a, 600, 400, 1.0);
        let m = marks(&a, &view, Layers::default());
        let svg = to_svg(&view, &m, "map <1>", "threshold 10 cm");
        assert!(svg.starts_with("<svg "));
        assert!(svg.contains("<title>map &lt;1&gt;</title>"));
        // One <text> per Text mark; centroids and particles as circles.
        let texts = m.iter().filter(|k| matches!(k, Mark::Text { .. })).count();
        assert_eq!(svg.matches("<text ").count(), texts);
        let circles: usize =
            m.iter().map(|k| if let Mark::Discs { centres, .. } = k { centres.len() } else { 0 }).sum();
        assert_eq!(svg.matches("<circle ").count(), circles);
        assert!(svg.contains(">5</text>"), "the weight is written as text");
        assert!(svg.trim_end().ends_with("</svg>"));
    }
}
