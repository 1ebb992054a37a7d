//! End-to-end test of `granseg reproduce`'s machinery on one small recipe: theory curves,
//! a sweep through the run cache with a stand-in engine (a function returning a summary
//! with known numbers), figures, CSV and reports. Checks that the SVG is well-formed XML,
//! the PNG has a valid signature and IHDR with the figure's size, the CSV columns are the
//! recipe's, the report's numbers are those of the run summaries, and a rerun is served
//! from the cache.

use granseg::recipes::driver::{ReproduceOptions, reproduce};
use granseg::recipes::engine::{Engine, FnEngine};
use granseg::recipes::{Budget, Recipe};
use granseg::report::{csv_columns, fmt_pm};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

const RECIPE: &str = r#"
version = 1
name = "mini"
title = "χ vs μ (test)"
[x]
quantity = "mu"
label = "μ = m₀/m"
scale = "log"
[y]
quantity = "chi"
label = "χ = T₀/T"
[[theory]]
label = "χ_II (Grad)"
quantity = "chi_II"
color = "red"
params = { d = 3, alpha = 0.9, alpha0 = 0.9, omega = 1.0 }
vary = { param = "mu", from = 0.5, to = 2.0, points = 9, spacing = "log" }
[[simulation]]
label = "stand-in engine"
engine = "dsmc"
color = "blue"
measure = "chi"
x = "mu"
params = { d = 3, alpha = 0.9, case = "II" }
compare = ["chi_II"]
base = { system = { d = 3, particles = 1000, alpha = 0.9 }, drive = { kind = "case_ii" } }
species = { template = { omega = 1.0, alpha0 = 0.9, particles = 100 }, vary = { mu = [0.5, 2.0] } }
[simulation.budget.quick]
"system.particles" = 500
"#;

/// The stand-in engine's chi for an impurity of mass ratio `mu` (any known function).
fn fake_chi(mu: f64) -> (f64, f64) {
    (1.0 + 0.1 * mu.ln(), 0.01 + 0.001 * mu)
}

static CALLS: AtomicUsize = AtomicUsize::new(0);

fn engines() -> BTreeMap<String, Box<dyn Engine>> {
    let mut m: BTreeMap<String, Box<dyn Engine>> = BTreeMap::new();
    m.insert(
        "dsmc".into(),
        Box::new(FnEngine::new("dsmc", |cfg: &toml::Table, _dir: &Path| {
            CALLS.fetch_add(1, Ordering::SeqCst);
            let imps: Vec<serde_json::Value> = cfg["impurity"]
                .as_array()
                .unwrap()
                .iter()
                .map(|s| {
                    let (v, e) = fake_chi(s["mu"].as_float().unwrap());
                    serde_json::json!({ "chi": { "value": v, "error": e } })
                })
                .collect();
            Ok(serde_json::json!({ "impurities": imps }))
        })),
    );
    m
}

/// Minimal XML well-formedness: every tag closed in order, one root, no stray `<`.
fn check_xml(s: &str) {
    let mut stack: Vec<String> = Vec::new();
    let mut rest = s.trim_start();
    if let Some(r) = rest.strip_prefix("<?xml") {
        rest = &r[r.find("?>").expect("unterminated XML declaration") + 2..];
    }
    let mut roots = 0;
    while let Some(i) = rest.find('<') {
        let text = &rest[..i];
        assert!(
            !text.contains('>') || stack.is_empty() && text.trim().is_empty(),
            "stray '>' in text {text:?}"
        );
        let end = rest[i..].find('>').expect("unterminated tag") + i;
        let tag = &rest[i + 1..end];
        assert!(!tag.contains('<'), "'<' inside tag {tag:?}");
        if let Some(name) = tag.strip_prefix('/') {
            let open = stack.pop().expect("closing tag without opening");
            assert_eq!(open, name.trim(), "mismatched closing tag");
        } else if tag.starts_with('!') || tag.starts_with('?') {
        } else {
            let name: String = tag
                .chars()
                .take_while(|c| !c.is_whitespace() && *c != '/')
                .collect();
            if stack.is_empty() {
                roots += 1;
            }
            if !tag.ends_with('/') {
                stack.push(name);
            }
        }
        rest = &rest[end + 1..];
    }
    assert!(stack.is_empty(), "unclosed tags {stack:?}");
    assert_eq!(roots, 1, "exactly one root element");
}

/// A decoded PNG: width, height, RGB pixels (row-major, alpha dropped).
struct Decoded {
    width: u32,
    height: u32,
    rgb: Vec<[u8; 3]>,
}

/// CRC-32 (ISO-HDLC), as PNG chunks use it.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = 0xffff_ffffu32;
    for &x in bytes {
        crc ^= x as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xedb8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// LSB-first bit reader of a DEFLATE stream.
struct Bits<'a> {
    b: &'a [u8],
    pos: usize,
    bit: u32,
    nbits: u32,
}

impl Bits<'_> {
    fn need(&mut self, n: u32) -> u32 {
        while self.nbits < n {
            let byte = *self.b.get(self.pos).expect("DEFLATE stream ends early") as u32;
            self.pos += 1;
            self.bit |= byte << self.nbits;
            self.nbits += 8;
        }
        let v = self.bit & ((1u32 << n) - 1);
        self.bit >>= n;
        self.nbits -= n;
        v
    }
}

/// Canonical Huffman code (counts per length, symbols in code order).
struct Huffman {
    count: [u16; 16],
    symbol: Vec<u16>,
}

impl Huffman {
    fn new(lengths: &[u8]) -> Huffman {
        let mut count = [0u16; 16];
        for &l in lengths {
            count[l as usize] += 1;
        }
        count[0] = 0;
        let mut offs = [0u16; 16];
        for l in 1..15 {
            offs[l + 1] = offs[l] + count[l];
        }
        let mut symbol = vec![0u16; lengths.len()];
        for (s, &l) in lengths.iter().enumerate() {
            if l != 0 {
                symbol[offs[l as usize] as usize] = s as u16;
                offs[l as usize] += 1;
            }
        }
        Huffman { count, symbol }
    }
    fn decode(&self, br: &mut Bits) -> u16 {
        let (mut code, mut first, mut index) = (0i32, 0i32, 0i32);
        for len in 1..16 {
            code |= br.need(1) as i32;
            let c = self.count[len] as i32;
            if code - c < first {
                return self.symbol[(index + code - first) as usize];
            }
            index += c;
            first += c;
            first <<= 1;
            code <<= 1;
        }
        panic!("invalid Huffman code in DEFLATE stream");
    }
}

/// Inflate a raw DEFLATE stream (RFC 1951: stored, fixed and dynamic Huffman blocks).
fn inflate(data: &[u8]) -> Vec<u8> {
    const LBASE: [u16; 29] = [
        3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115,
        131, 163, 195, 227, 258,
    ];
    const LEXT: [u8; 29] = [
        0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0,
    ];
    const DBASE: [u16; 30] = [
        1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129, 193, 257, 385, 513, 769, 1025, 1537,
        2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577,
    ];
    const DEXT: [u8; 30] = [
        0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12,
        13, 13,
    ];
    let mut br = Bits {
        b: data,
        pos: 0,
        bit: 0,
        nbits: 0,
    };
    let mut out: Vec<u8> = Vec::new();
    loop {
        let last = br.need(1) == 1;
        match br.need(2) {
            0 => {
                br.bit = 0;
                br.nbits = 0;
                let p = br.pos;
                let len = u16::from_le_bytes([data[p], data[p + 1]]);
                let nlen = u16::from_le_bytes([data[p + 2], data[p + 3]]);
                assert_eq!(len, !nlen, "stored block LEN/NLEN");
                out.extend_from_slice(&data[p + 4..p + 4 + len as usize]);
                br.pos = p + 4 + len as usize;
            }
            t @ (1 | 2) => {
                let (lit, dist) = if t == 1 {
                    let mut l = [8u8; 288];
                    l[144..256].fill(9);
                    l[256..280].fill(7);
                    (Huffman::new(&l), Huffman::new(&[5u8; 30]))
                } else {
                    let hlit = br.need(5) as usize + 257;
                    let hdist = br.need(5) as usize + 1;
                    let hclen = br.need(4) as usize + 4;
                    const ORDER: [usize; 19] = [
                        16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15,
                    ];
                    let mut cl = [0u8; 19];
                    for &o in ORDER.iter().take(hclen) {
                        cl[o] = br.need(3) as u8;
                    }
                    let clh = Huffman::new(&cl);
                    let mut lengths = Vec::with_capacity(hlit + hdist);
                    while lengths.len() < hlit + hdist {
                        match clh.decode(&mut br) {
                            s @ 0..=15 => lengths.push(s as u8),
                            16 => {
                                let prev = *lengths.last().expect("repeat without a length");
                                let n = 3 + br.need(2);
                                lengths.extend(std::iter::repeat_n(prev, n as usize));
                            }
                            17 => {
                                let n = 3 + br.need(3);
                                lengths.extend(std::iter::repeat_n(0, n as usize));
                            }
                            _ => {
                                let n = 11 + br.need(7);
                                lengths.extend(std::iter::repeat_n(0, n as usize));
                            }
                        }
                    }
                    assert_eq!(lengths.len(), hlit + hdist, "code lengths overrun");
                    (
                        Huffman::new(&lengths[..hlit]),
                        Huffman::new(&lengths[hlit..]),
                    )
                };
                loop {
                    let s = lit.decode(&mut br) as usize;
                    if s < 256 {
                        out.push(s as u8);
                    } else if s == 256 {
                        break;
                    } else {
                        let i = s - 257;
                        let len = LBASE[i] as usize + br.need(LEXT[i] as u32) as usize;
                        let di = dist.decode(&mut br) as usize;
                        let d = DBASE[di] as usize + br.need(DEXT[di] as u32) as usize;
                        assert!(d <= out.len(), "distance beyond the output");
                        let start = out.len() - d;
                        for k in 0..len {
                            let b = out[start + k];
                            out.push(b);
                        }
                    }
                }
            }
            _ => panic!("reserved DEFLATE block type"),
        }
        if last {
            return out;
        }
    }
}

/// Parse and decode a PNG completely: signature, every chunk's CRC, IHDR first and IEND
/// last, the zlib stream (header and Adler-32), the scanline filters; 8-bit RGB or RGBA.
fn decode_png(b: &[u8]) -> Decoded {
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    let be = |o: usize| u32::from_be_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
    let mut pos = 8;
    let mut chunks: Vec<([u8; 4], &[u8])> = Vec::new();
    while pos < b.len() {
        let len = be(pos) as usize;
        let ty: [u8; 4] = b[pos + 4..pos + 8].try_into().unwrap();
        let data = &b[pos + 8..pos + 8 + len];
        assert_eq!(
            crc32(&b[pos + 4..pos + 8 + len]),
            be(pos + 8 + len),
            "CRC of chunk {}",
            String::from_utf8_lossy(&ty)
        );
        chunks.push((ty, data));
        pos += 12 + len;
    }
    assert_eq!(pos, b.len(), "trailing bytes after the last chunk");
    assert_eq!(&chunks[0].0, b"IHDR", "IHDR first");
    assert_eq!(&chunks.last().unwrap().0, b"IEND", "IEND last");
    let ihdr = chunks[0].1;
    assert_eq!(ihdr.len(), 13);
    let w = u32::from_be_bytes(ihdr[0..4].try_into().unwrap());
    let h = u32::from_be_bytes(ihdr[4..8].try_into().unwrap());
    assert_eq!(ihdr[8], 8, "bit depth");
    let channels = match ihdr[9] {
        2 => 3usize,
        6 => 4,
        c => panic!("colour type {c} (expected RGB or RGBA)"),
    };
    assert_eq!(ihdr[12], 0, "no interlace");
    let z: Vec<u8> = chunks
        .iter()
        .filter(|c| &c.0 == b"IDAT")
        .flat_map(|c| c.1.iter().copied())
        .collect();
    assert_eq!(z[0] & 0x0f, 8, "zlib: deflate");
    assert_eq!(
        (z[0] as u16 * 256 + z[1] as u16) % 31,
        0,
        "zlib header check"
    );
    let raw = inflate(&z[2..]);
    let (mut a, mut bb) = (1u32, 0u32);
    for &x in &raw {
        a = (a + x as u32) % 65521;
        bb = (bb + a) % 65521;
    }
    let n = z.len();
    let adler = u32::from_be_bytes(z[n - 4..].try_into().unwrap());
    assert_eq!((bb << 16) | a, adler, "zlib Adler-32");
    let stride = w as usize * channels;
    assert_eq!(raw.len(), h as usize * (stride + 1), "image data size");
    let mut img = vec![0u8; h as usize * stride];
    for y in 0..h as usize {
        let f = raw[y * (stride + 1)];
        let line = &raw[y * (stride + 1) + 1..(y + 1) * (stride + 1)];
        for x in 0..stride {
            let left = if x >= channels {
                img[y * stride + x - channels]
            } else {
                0
            };
            let up = if y > 0 { img[(y - 1) * stride + x] } else { 0 };
            let ul = if y > 0 && x >= channels {
                img[(y - 1) * stride + x - channels]
            } else {
                0
            };
            let pred = match f {
                0 => 0,
                1 => left,
                2 => up,
                3 => ((left as u16 + up as u16) / 2) as u8,
                4 => {
                    let p = left as i16 + up as i16 - ul as i16;
                    let (pa, pb, pc) = (
                        (p - left as i16).abs(),
                        (p - up as i16).abs(),
                        (p - ul as i16).abs(),
                    );
                    if pa <= pb && pa <= pc {
                        left
                    } else if pb <= pc {
                        up
                    } else {
                        ul
                    }
                }
                _ => panic!("filter type {f} in row {y}"),
            };
            img[y * stride + x] = line[x].wrapping_add(pred);
        }
    }
    let rgb = img.chunks(channels).map(|p| [p[0], p[1], p[2]]).collect();
    Decoded {
        width: w,
        height: h,
        rgb,
    }
}

/// The SVG is well-formed XML ([`check_xml`]), its root is an `<svg>` of the figure's size,
/// it names every label of `texts` (axis labels, legend entries, in Unicode) and draws at
/// least `symbols` circles (the simulation symbols).
fn check_svg(svg: &str, w: u32, h: u32, texts: &[&str], symbols: usize) {
    check_xml(svg);
    let root = &svg[svg.find("<svg").expect("an <svg> root")..];
    let root = &root[..root.find('>').unwrap()];
    assert!(
        root.contains(&format!("width=\"{w}\"")) && root.contains(&format!("height=\"{h}\"")),
        "SVG size in {root}"
    );
    for t in texts {
        assert!(svg.contains(t), "SVG lacks the text {t:?}");
    }
    assert!(svg.contains("<polyline"), "SVG draws no line");
    let circles = svg.matches("<circle").count();
    assert!(
        circles >= symbols,
        "{circles} circles, want at least {symbols}"
    );
}

/// The cells of the Markdown table rows of `md` that start with `| <first> |`.
fn md_rows(md: &str, first: &str) -> Vec<Vec<String>> {
    md.lines()
        .filter(|l| l.starts_with(&format!("| {first} |")))
        .map(|l| {
            l.trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect()
}

/// The `<td>` cells of the HTML table rows of `html` whose first cell is `first`.
fn html_rows(html: &str, first: &str) -> Vec<Vec<String>> {
    html.lines()
        .filter(|l| l.starts_with(&format!("<tr><td>{first}</td>")))
        .map(|l| {
            l.split("<td>")
                .skip(1)
                .map(|c| c.split("</td>").next().unwrap_or("").to_string())
                .collect()
        })
        .collect()
}

/// The PNG is decoded completely ([`decode_png`]: every chunk's CRC, the zlib stream with
/// its Adler-32, the scanline filters), has the figure's size, and is a drawing, not a blank
/// page: it holds white background, black axes and every colour named in `colours`.
fn check_png(b: &[u8], w: u32, h: u32, colours: &[[u8; 3]]) {
    let img = decode_png(b);
    assert_eq!((img.width, img.height), (w, h), "PNG size");
    assert_eq!(img.rgb.len(), (w * h) as usize);
    let white = img.rgb.iter().filter(|p| **p == [255, 255, 255]).count();
    assert!(white > img.rgb.len() / 2, "mostly white background");
    for c in [[0u8, 0, 0]].iter().chain(colours) {
        assert!(
            img.rgb.contains(c),
            "colour {c:?} is drawn nowhere in the PNG"
        );
    }
}

#[test]
fn small_recipe_end_to_end() {
    let recipe = Recipe::parse(RECIPE, "mini.toml").unwrap();
    let out = std::env::temp_dir().join(format!("granseg-reproduce-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let opts = ReproduceOptions::new(Budget::Quick, 2, out.clone());
    let rep = reproduce(std::slice::from_ref(&recipe), &engines(), &opts).unwrap();
    assert_eq!(
        CALLS.load(Ordering::SeqCst),
        1,
        "one run (two species in one gas)"
    );
    let (fd, files) = &rep.figures[0];

    // SVG: well-formed, the figure's size, Greek axis labels, legend, two symbols.
    let (w, h) = fd.figure.size;
    let svg = std::fs::read_to_string(&files.svg).unwrap();
    check_svg(
        &svg,
        w,
        h,
        &["μ = m₀/m", "χ = T₀/T", "χ_II (Grad)", "stand-in engine"],
        2,
    );
    // PNG: decoded, the figure's size, the recipe's red line and blue symbols drawn.
    check_png(
        &std::fs::read(&files.png).unwrap(),
        w,
        h,
        &[[0xd6, 0x27, 0x28], [0x1f, 0x5f, 0xbf]],
    );

    // CSV: the columns the recipe names (x = mu, y = chi, their errors); the simulation
    // rows carry the summary numbers.
    let mut rdr = csv::Reader::from_path(&files.csv).unwrap();
    let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(
        header,
        ["series", "kind", "mu", "chi", "chi_err", "mu_err", "run"]
    );
    assert_eq!(header, csv_columns(&recipe));
    let mut sim_rows = 0;
    let mut theory_rows = 0;
    for r in rdr.records() {
        let r = r.unwrap();
        let x: f64 = r[2].parse().unwrap();
        let y: f64 = r[3].parse().unwrap();
        match &r[1] {
            "simulation" => {
                let (v, e) = fake_chi(x);
                assert_eq!(y, v);
                assert_eq!(r[4].parse::<f64>().unwrap(), e);
                sim_rows += 1;
            }
            "theory" => {
                // Independent of the report: the theory crate's chi_II at the same point.
                let mech = granseg_core::Mechanics::new(3, 0.9, 0.9, x, 1.0).unwrap();
                let chi = granseg_theory::shear::impurity::temperature_ratio(&mech).unwrap();
                assert!((y - chi).abs() <= 1e-12 * chi, "{y} vs {chi}");
                theory_rows += 1;
            }
            k => panic!("unknown kind {k}"),
        }
    }
    assert_eq!((sim_rows, theory_rows), (2, 9));

    // Report: the table's numbers are the summaries', in both report files.
    let md = std::fs::read_to_string(&rep.report_md).unwrap();
    let html = std::fs::read_to_string(&rep.report_html).unwrap();
    assert_eq!(fd.table.len(), 2);
    for row in &fd.table {
        let m = row.sim.as_ref().unwrap();
        let mu = if row.params.contains("mu = 1/2") {
            0.5
        } else {
            2.0
        };
        assert_eq!((m.value, m.error), fake_chi(mu));
        let cell = fmt_pm(m.value, m.error);
        assert!(md.contains(&cell), "report.md lacks {cell}");
        assert!(html.contains(&cell), "report.html lacks {cell}");
        let t = row.theory[0].theory.as_ref().unwrap();
        let dev = format!("{:+.1}", 100.0 * (m.value - t) / t);
        assert!(md.contains(&dev), "report.md lacks the deviation {dev}");
    }
    // The table rows cell by cell, in both files: parameters, quantity, the summary's value
    // ± error, the theory value (recomputed here from the theory crate), the deviation in
    // percent and in error bars.
    let md_table = md_rows(&md, "stand-in engine");
    let html_table = html_rows(&html, "stand-in engine");
    assert_eq!(md_table.len(), 2, "two table rows in report.md");
    assert_eq!(
        html_table, md_table,
        "report.html has the rows of report.md"
    );
    for cells in &md_table {
        assert_eq!(cells.len(), 7, "{cells:?}");
        let mu = if cells[1].contains("mu = 1/2") {
            0.5
        } else {
            2.0
        };
        assert!(cells[1].contains("alpha = 0.9") && cells[1].contains("case = II"));
        assert_eq!(cells[2], "chi");
        let (v, e) = fake_chi(mu);
        assert_eq!(cells[3], fmt_pm(v, e));
        // The printed numbers are the summary's to the printed precision.
        let (pv, pe) = cells[3].split_once(" ± ").unwrap();
        let decimals = pe.split('.').nth(1).map_or(0, |d| d.len()) as i32;
        let half_ulp = 0.5 * 10f64.powi(-decimals) + 1e-12;
        assert!(
            (pv.parse::<f64>().unwrap() - v).abs() <= half_ulp,
            "{pv} vs {v}"
        );
        assert!(
            (pe.parse::<f64>().unwrap() - e).abs() <= half_ulp,
            "{pe} vs {e}"
        );
        let mech = granseg_core::Mechanics::new(3, 0.9, 0.9, mu, 1.0).unwrap();
        let t = granseg_theory::shear::impurity::temperature_ratio(&mech).unwrap();
        let shown: f64 = cells[4].parse().unwrap();
        assert!((shown - t).abs() < 5e-4, "theory {shown} vs {t}");
        let pct: f64 = cells[5].parse().unwrap();
        let bars: f64 = cells[6].parse().unwrap();
        assert!((pct - 100.0 * (v - t) / t).abs() <= 0.05 + 1e-9, "{pct}");
        assert!((bars - (v - t) / e).abs() <= 0.05 + 1e-9, "{bars}");
    }
    // Self-contained: the PNG embedded, no external references.
    assert!(html.contains("data:image/png;base64,") && !html.contains("src=\"mini.png\""));
    assert!(!html.contains("href=") && !html.contains("<link") && !html.contains("<script"));
    for src in html.split("src=\"").skip(1) {
        assert!(
            src.starts_with("data:"),
            "external src {}",
            &src[..40.min(src.len())]
        );
    }

    // Rerun: served from the cache, same numbers.
    let rep2 = reproduce(std::slice::from_ref(&recipe), &engines(), &opts).unwrap();
    assert_eq!(CALLS.load(Ordering::SeqCst), 1, "rerun must not run again");
    assert!(rep2.outcomes.values().all(|o| o.cached));
    assert_eq!(rep2.figures[0].0.table, fd.table);
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn builtin_recipes_parse_and_expand() {
    let all = granseg::recipes::driver::builtin_recipes().unwrap();
    let names: Vec<&str> = all.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "fig2a",
            "fig2b",
            "fig3",
            "fig4",
            "fig5",
            "lambda_dilute",
            "p0yy_case2"
        ]
    );
    for b in [Budget::Quick, Budget::Paper] {
        let runs = granseg::recipes::driver::all_runs(&all, b).unwrap();
        assert!(runs.len() >= 20, "{}", runs.len());
    }
    // The repository's recipes/ are the built-in ones.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../recipes");
    let from_dir = granseg::recipes::load_dir(&dir).unwrap();
    assert_eq!(from_dir, all);
}

const DSMC_RECIPE: &str = r#"
version = 1
name = "mini_dsmc"
title = "χ vs μ (short DSMC)"
[x]
quantity = "mu"
label = "μ"
scale = "log"
[y]
quantity = "chi"
label = "χ"
[[theory]]
label = "χ_II (Grad)"
quantity = "chi_II"
params = { d = 3, alpha = 0.9, alpha0 = 0.9, omega = 1.0 }
vary = { param = "mu", from = 0.5, to = 2.0, points = 5, spacing = "log" }
[[simulation]]
label = "DSMC"
engine = "dsmc"
measure = "chi"
x = "mu"
params = { d = 3, alpha = 0.9, case = "II" }
compare = ["chi_II"]
[simulation.base]
system = { d = 3, particles = 3000, h = 12.0, temperature_ratio = 2.0, alpha = 0.9 }
drive = { kind = "case_ii" }
sampling = { blocks = 3, block_time = 5.0, transient_min = 10.0, transient_max = 20.0 }
[simulation.species]
template = { omega = 1.0, alpha0 = 0.9, particles = 500 }
vary = { mu = [0.5, 2.0] }
[[simulation.table]]
label = "DSMC λ*"
measure = "lambda_star"
compare = ["lambda_star_grad"]
"#;

/// A very short real DSMC run through `granseg dsmc run` (the binary under test): the
/// report's numbers are those of the run's own `summary.json`.
#[test]
fn short_dsmc_recipe_end_to_end() {
    let recipe = Recipe::parse(DSMC_RECIPE, "mini_dsmc.toml").unwrap();
    let out = std::env::temp_dir().join(format!("granseg-reproduce-dsmc-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let opts = ReproduceOptions::new(Budget::Quick, 1, out.clone());
    let engines = granseg::recipes::engine::engines(env!("CARGO_BIN_EXE_granseg").into(), Some(1));
    let rep = reproduce(std::slice::from_ref(&recipe), &engines, &opts).unwrap();
    assert_eq!(rep.outcomes.len(), 1);
    let o = rep.outcomes.values().next().unwrap();
    assert!(o.summary.is_ok(), "{:?}", o.summary);
    let (fd, files) = &rep.figures[0];
    let (w, h) = fd.figure.size;
    check_svg(
        &std::fs::read_to_string(&files.svg).unwrap(),
        w,
        h,
        &["μ", "χ", "χ_II (Grad)", "DSMC"],
        2,
    );
    check_png(&std::fs::read(&files.png).unwrap(), w, h, &[]);
    // The run's own summary, read from its directory.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(o.dir.join("summary.json")).unwrap())
            .unwrap();
    let md = std::fs::read_to_string(&rep.report_md).unwrap();
    let html = std::fs::read_to_string(&rep.report_html).unwrap();
    // Two chi rows (one per species), then the companion lambda* row of the gas.
    assert_eq!(fd.table.len(), 3);
    let chi_of = |k: usize| {
        let chi = &summary["measured"]["impurities"][k]["chi"]["dsmc"];
        (
            chi["value"].as_f64().unwrap(),
            chi["error"].as_f64().unwrap(),
        )
    };
    for (k, row) in fd.table[..2].iter().enumerate() {
        let m = row.sim.as_ref().unwrap();
        assert_eq!((m.value, m.error), chi_of(k));
        let cell = fmt_pm(m.value, m.error);
        assert!(md.contains(&cell), "report.md lacks {cell}");
    }
    let ls = &summary["measured"]["thermal_conductivity_lambda_star"]["dsmc"];
    let companion = &fd.table[2];
    assert_eq!(companion.series, "DSMC λ*");
    let m = companion.sim.as_ref().unwrap();
    assert_eq!(
        (m.value, m.error),
        (ls["value"].as_f64().unwrap(), ls["error"].as_f64().unwrap())
    );
    // Its own table, with its own theory column, in both report files.
    let rows = md_rows(&md, "DSMC λ*");
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0][3], fmt_pm(m.value, m.error));
    assert_eq!(html_rows(&html, "DSMC λ*"), rows);
    assert!(md.contains("| theory lambda_star_grad |"), "{md}");
    // The CSV: the recipe's columns; the simulation rows are the summary's chi (the
    // companion quantity is not drawn and has no rows).
    let mut rdr = csv::Reader::from_path(&files.csv).unwrap();
    let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header, csv_columns(&recipe));
    let sim: Vec<(f64, f64, f64)> = rdr
        .records()
        .map(|r| r.unwrap())
        .filter(|r| &r[1] == "simulation")
        .map(|r| {
            (
                r[2].parse().unwrap(),
                r[3].parse().unwrap(),
                r[4].parse().unwrap(),
            )
        })
        .collect();
    assert_eq!(sim.len(), 2);
    for (k, (mu, chi, err)) in sim.into_iter().enumerate() {
        assert_eq!(mu, [0.5, 2.0][k]);
        assert_eq!((chi, err), chi_of(k));
    }
    std::fs::remove_dir_all(&out).ok();
}
