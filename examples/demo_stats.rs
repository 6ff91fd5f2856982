//! Print what the demo model produces (traces, stations) and draw a map as SVG.
use georibbon::demo::DemoModel;
use std::fmt::Write;
fn main() {
    let m = DemoModel::default();
    let dem = m.dem();
    let traces = m.traces(&dem);
    let st = m.stations(&dem, &traces);
    let (mn, mx) = dem.values.iter().fold((f64::MAX, f64::MIN), |a, &v| (a.0.min(v), a.1.max(v)));
    println!("dem {}x{} z {mn}..{mx}", dem.ncols, dem.nrows);
    for t in &traces { println!("{} {} pts {}", t.name, t.kind, t.points.len()); }
    println!("stations {} overturned {} strays {}", st.len(), st.iter().filter(|s| s.overturned).count(), st.iter().filter(|s| s.near.is_empty()).count());
    let w = dem.ncols as f64 * dem.cell; let h = dem.nrows as f64 * dem.cell;
    let mut s = String::new();
    writeln!(s, "<svg xmlns='http://www.w3.org/2000/svg' width='900' height='{}' viewBox='0 0 {w} {h}'>", (900.0*h/w) as i32).unwrap();
    for r in 0..dem.nrows { for c in 0..dem.ncols { let v = dem.values[r*dem.ncols+c]; let g = ((v-mn)/(mx-mn)*200.0+40.0) as u8;
        writeln!(s, "<rect x='{}' y='{}' width='20.5' height='20.5' fill='rgb({g},{g},{g})'/>", c as f64*20.0, r as f64*20.0).unwrap(); } }
    for t in &traces { let col = if t.kind=="fault" {"red"} else if t.name.starts_with("top_B") {"blue"} else {"green"};
        let pts: Vec<String> = t.points.iter().map(|(x,y)| format!("{},{}", x-dem.x0, dem.ytop-y)).collect();
        writeln!(s, "<polyline points='{}' fill='none' stroke='{col}' stroke-width='15'/>", pts.join(" ")).unwrap(); }
    for p in &st { let col = if p.overturned {"orange"} else if p.near.is_empty() {"magenta"} else {"yellow"};
        writeln!(s, "<circle cx='{}' cy='{}' r='40' fill='{col}'/>", p.x-dem.x0, dem.ytop-p.y).unwrap(); }
    s.push_str("</svg>\n");
    std::fs::write("/tmp/demo_map.svg", s).unwrap();
}
