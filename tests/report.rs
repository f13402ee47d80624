//! `skater report`: a self-contained page of the bundled session (Chromium reads it in
//! tests/third_party/check_report.py).

mod common;

use common::{sample, skater, stderr};

#[test]
fn the_report_of_a_straight_is_one_page_with_its_strokes_plots_constants_and_nothing_external() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.html");
    let result = skater(&[
        "report".as_ref(),
        sample().as_os_str(),
        "--straight".as_ref(),
        "2".as_ref(),
        "--no-pictures".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(result.status.success(), "{}", stderr(&result));
    let page = std::fs::read_to_string(&out).unwrap();
    assert!(page.starts_with("<!DOCTYPE html>") && page.trim_end().ends_with("</html>"));
    assert_eq!(page.matches("<section class=\"straight\"").count(), 1);
    assert!(page.contains("Straight 2 ("), "numbered from 1");
    assert_eq!(
        page.matches("<tr class=\"stroke\">").count(),
        11,
        "a row per stroke"
    );
    assert!(page.matches("<svg class=\"plot\"").count() >= 4);
    assert!(page.contains("air friction k1") && page.contains("N s²/m²"));
    assert!(page.contains("Energy audit"));
    assert!(!page.contains("<img"), "--no-pictures");
    for external in ["src=\"http", "href=\"http", "<script", "<link"] {
        assert!(!page.contains(external), "{external}");
    }
    // A wrong straight: the one message with the valid range.
    let wrong = skater(&[
        "report".as_ref(),
        sample().as_os_str(),
        "--straight".as_ref(),
        "9".as_ref(),
        "--out".as_ref(),
        dir.path().join("x.html").as_os_str(),
    ]);
    assert_eq!(wrong.status.code(), Some(2));
    assert!(stderr(&wrong).contains("1–3"), "{}", stderr(&wrong));
    assert!(!dir.path().join("x.html").exists());
}
