"""The page in a real browser: Debian's headless Chromium driven by selenium loads the page,
uploads a photo, picks ``ink``, drags a slider, downloads the SVG (which must parse and have
strokes) and saves a screenshot as a test artifact (its path is printed)."""

from __future__ import annotations

import re
import shutil
import time
from pathlib import Path

import pytest

CHROMIUM, DRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"

pytestmark = pytest.mark.skipif(
    not (Path(CHROMIUM).exists() and Path(DRIVER).exists()),
    reason="Debian's chromium and chromium-driver are not installed "
           "(apt-get install chromium chromium-driver; .ci/run does)")


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    webdriver = pytest.importorskip("selenium.webdriver", reason="selenium is not installed (the web extra)")
    from selenium.webdriver.chrome.service import Service

    downloads = tmp_path_factory.mktemp("downloads")
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--disable-dev-shm-usage", "--window-size=1400,1000",
                 f"--user-data-dir={tmp_path_factory.mktemp('chromium-profile')}"):
        opts.add_argument(flag)
    opts.add_experimental_option("prefs", {"download.default_directory": str(downloads),
                                           "download.prompt_for_download": False})
    drv = webdriver.Chrome(service=Service(DRIVER), options=opts)  # no driver download: a path
    drv.execute_cdp_cmd("Page.setDownloadBehavior", {"behavior": "allow", "downloadPath": str(downloads)})
    drv.downloads = downloads
    try:
        yield drv
    finally:
        drv.quit()


def _wait(drv, cond, timeout=60, what="condition"):
    from selenium.webdriver.support.ui import WebDriverWait

    try:
        return WebDriverWait(drv, timeout, poll_frequency=0.1).until(lambda d: cond(d))
    except Exception:
        msg = drv.find_element("id", "message").text
        raise AssertionError(f"timed out waiting for {what}; the page says: {msg!r}") from None


def test_page_upload_ink_slider_svg_download(browser, live_server, quarter_mp_jpeg, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    from vectorize import read_svg

    drv = browser
    photo = tmp_path / "coffee.jpg"
    photo.write_bytes(quarter_mp_jpeg)
    drv.get(live_server.url + "/")
    _wait(drv, lambda d: d.find_element(By.TAG_NAME, "body").get_attribute("data-ready") == "1", 20, "the page")
    styles = [o.get_attribute("value") for o in Select(drv.find_element(By.ID, "style")).options]
    import sketchify

    assert styles == list(sketchify.STYLES)
    texts = [o.text for o in Select(drv.find_element(By.ID, "style")).options]
    assert texts == list(sketchify.STYLES)  # names only: nothing cut off in the menu

    drv.find_element(By.ID, "file").send_keys(str(photo))
    _wait(drv, lambda d: "578×433" in d.find_element(By.ID, "photo-info").text, 30, "the upload")
    Select(drv.find_element(By.ID, "style")).select_by_value("ink")
    assert "flow-based DoG" in drv.find_element(By.ID, "style-desc").text
    _wait(drv, lambda d: d.find_element(By.ID, "dl-svg").is_enabled(), 60, "the first SVG")

    # human labels beside the sliders, the parameter's own name and meaning under them
    label = drv.find_element(By.CSS_SELECTOR, "label[for='p-phi']")
    assert label.text == "line sharpness" and "phi" in label.get_attribute("title")
    # drag the phi slider (live previews while dragging, full size and a new SVG on release)
    slider = drv.find_element(By.ID, "p-phi")
    before = slider.get_attribute("value")
    ActionChains(drv).click_and_hold(slider).move_by_offset(12, 0).pause(0.3).move_by_offset(12, 0).release().perform()
    after = slider.get_attribute("value")
    assert after != before
    phi = float(slider.find_element(By.XPATH, "../div[@class='top']/input").get_attribute("value"))
    assert phi > 40  # moved right from the default
    _wait(drv, lambda d: "578×433 ·" in d.find_element(By.ID, "raster-stats").text, 60, "the full-size raster")
    _wait(drv, lambda d: d.find_element(By.ID, "dl-svg").is_enabled(), 60, "the SVG after the drag")

    # the SVG on A4 with a 0.5 mm pen, downloaded by the browser
    Select(drv.find_element(By.ID, "paper")).select_by_value("a4")
    drv.find_element(By.ID, "dl-svg").click()
    _wait(drv, lambda d: [p for p in drv.downloads.glob("*.svg")], 30, "the download")
    svg = next(drv.downloads.glob("*.svg"))
    time.sleep(0.2)
    strokes, size = read_svg(svg)
    assert len(strokes) > 20 and (size["width"], size["height"]) == (578, 433)
    assert 'width="297mm"' in svg.read_text()
    assert svg.name == "coffee-ink.svg"
    assert drv.find_element(By.ID, "message").get_attribute("hidden")  # no error shown

    # the pencil style's tone as stipples, downloaded and read back
    old_stats = drv.find_element(By.ID, "svg-stats").text
    Select(drv.find_element(By.ID, "tone")).select_by_value("stipple")
    Select(drv.find_element(By.ID, "ink")).select_by_value("black")
    Select(drv.find_element(By.ID, "style")).select_by_value("pencil")
    _wait(drv, lambda d: d.find_element(By.ID, "dl-svg").is_enabled()
          and d.find_element(By.ID, "svg-stats").text not in ("", old_stats), 120, "the stippled SVG")
    drv.find_element(By.ID, "dl-svg").click()
    _wait(drv, lambda d: [p for p in drv.downloads.glob("coffee-pencil*.svg")], 30, "the stipple download")
    time.sleep(0.2)
    dots_svg = next(drv.downloads.glob("coffee-pencil*.svg"))
    text = dots_svg.read_text()
    assert 'data-pen-width-mm="0.3"' in text and set(re.findall(r'stroke="(#[0-9a-f]{6})"', text)) == {"#000000"}
    dots = text.split('id="layer3"')[1].split("</g>\n</g>")[0].count("<path")
    assert dots > 200, dots  # one short path per stipple
    ranges = " ".join(e.text for e in drv.find_elements(By.CSS_SELECTOR, "#sliders .range"))
    assert "kernel_fraction, default 0.03333" in ranges and "0.0333333" not in ranges  # no raw floats

    shot = tmp_path / "sketchify-serve.png"
    drv.execute_script("window.scrollTo(0, 0)")
    drv.save_screenshot(str(shot))
    print(f"\nscreenshot: {shot}")
    assert shot.stat().st_size > 10_000


def test_page_shows_a_clear_message_for_a_non_image(browser, live_server, tmp_path):
    from selenium.webdriver.common.by import By

    drv = browser
    bad = tmp_path / "notes.jpg"
    bad.write_text("this is not a photo")
    drv.get(live_server.url + "/")
    _wait(drv, lambda d: d.find_element(By.TAG_NAME, "body").get_attribute("data-ready") == "1", 20, "the page")
    drv.find_element(By.ID, "file").send_keys(str(bad))
    _wait(drv, lambda d: "cannot read the image" in d.find_element(By.ID, "message").text, 20, "the message")
    assert shutil.which  # the page stays usable: the file input is still there
    assert drv.find_element(By.ID, "file")
