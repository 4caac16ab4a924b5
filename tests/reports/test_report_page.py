"""The report page from a build summary: opens on the key results beside Fig. 3.7, keeps the
thesis' printed numbers apart from closed forms evaluated, chapters with figures and their
values, collapsed detail blocks, no external resources."""
import re
from html.parser import HTMLParser

import pytest

from reports.html import HEADLINE_FIGURE, chapter_of_value, render_index
from reports.registry import SOURCES, VALUES, load_all

load_all()


def _value(vid, **kw):
    spec = VALUES[vid]
    row = {"id": vid, "status": "computed", "description": spec.description, "published": spec.published,
           "source": spec.source, "printed_in_thesis": spec.printed, "closed_form_evaluated": spec.closed_form,
           "headline": spec.headline, "figure": spec.figure, "computed": float(spec.published) + 1e-6,
           "unit": spec.unit, "tolerance": spec.implied_tolerance(), "agrees": True, "reference": spec.reference,
           "method": "m", "second_value": None, "second_method": "", "note": "", "reason": "", "seconds": 0.1}
    row.update(kw)
    return row


def _figure(fid, status="built"):
    return {"id": fid, "status": status, "title": f"title {fid}", "caption": f"caption {fid}",
            "method": f"method {fid}", "seconds": 1.0, "error": "NumericalFailure: boom"}


def _summary(values=None, figures=None):
    figures = figures or [_figure(f) for f in ("fig1_3", "fig2_2", "fig3_1b", "fig3_3b", HEADLINE_FIGURE)]
    values = values or [_value(v) for v in VALUES]
    return {"quick": True, "seconds": 12.0, "environment": {"python": "3", "code_version": "abc"},
            "figures": figures, "values": values,
            "derivation_checks": [{"model": "crawler", "name": "V", "identity": "a = b", "passed": True,
                                   "detail": "", "reference": "(1.49)"},
                                  {"model": "rod-gravi", "name": "F", "identity": "c = d", "passed": True,
                                   "detail": "", "reference": "(3.35)"}]}


class _Page(HTMLParser):
    """Elements in document order with their id, the cells of each table row, and every URL."""

    def __init__(self):
        super().__init__()
        self.order, self.urls, self.rows, self.tags = [], [], {}, []
        self._row = None
        self._cell = None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        self.tags.append(tag)
        if "id" in attrs:
            self.order.append(attrs["id"])
        for key in ("src", "href"):
            if key in attrs:
                self.urls.append(attrs[key])
        if tag == "tr":
            self._row = (attrs.get("id"), [])
        if tag in ("td", "th") and self._row is not None:
            self._cell = []

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None and self._row is not None:
            self._row[1].append("".join(self._cell).strip())
            self._cell = None
        if tag == "tr" and self._row is not None:
            if self._row[0]:
                self.rows.setdefault(self._row[0], []).append(self._row[1])
            self._row = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


def page(summary) -> _Page:
    p = _Page()
    p.feed(render_index(summary))
    return p


def test_headline_comes_first_with_fig_3_7_beside_it():
    p = page(_summary())
    assert p.order.index("headline") < p.order.index("headline-figure") < p.order.index("chapter1")
    assert p.order.index("chapter1") < p.order.index("chapter2") < p.order.index("chapter3") < \
        p.order.index("environment")
    html = render_index(_summary())
    headline = html[html.index("id='headline'"):html.index("id='chapter1'")]
    assert f"src='{HEADLINE_FIGURE}.png'" in headline
    for vid, spec in VALUES.items():
        assert (f"id='value-{vid}'" in headline) == bool(spec.headline), vid


def test_headline_holds_the_key_results_of_the_thesis():
    wanted = {"y_star", "y_star_discrete", "ell_star_gravi", "ell_star_gravi_cm", "ell_star_pg_a", "ell_star_pg_b",
              "ell_star_pg_c", "ell_star_pg_d", "ell_star_pg_cm", "tau_g_star", "tau_g_tilde", "flutter_period",
              "alpha0"}
    assert {v for v, s in VALUES.items() if s.headline} == wanted
    for vid in wanted:
        assert VALUES[vid].figure, f"{vid} links to no figure"


def test_a_closed_form_is_never_shown_as_printed_in_the_thesis():
    p = page(_summary())
    html = render_index(_summary())
    assert SOURCES["printed"] in html and SOURCES["closed_form"] in html
    for vid, spec in VALUES.items():
        for cells in p.rows[f"value-{vid}"]:
            printed, closed = cells[1], cells[2]
            if spec.source == "printed":
                assert printed.startswith(spec.published) and closed == "—", (vid, cells)
            else:
                assert printed == "—" and closed.startswith(spec.published), (vid, cells)


def test_a_failed_value_shows_as_failed_with_its_error():
    values = [_value(v) for v in VALUES]
    values[0] = _value(values[0]["id"], status="failed", computed=None, agrees=False,
                       error="NumericalFailure: no Hopf point")
    html = render_index(_summary(values))
    assert "FAILED" in html and "NumericalFailure: no Hopf point" in html
    assert "Not computed (the build fails)" in html


def test_each_figure_carries_caption_method_and_its_own_values():
    html = render_index(_summary())
    block = html[html.index("id='fig3_3b'"):]
    block = block[:block.index("</figure>")]
    assert "caption fig3_3b" in block and "method fig3_3b" in block
    for vid, spec in VALUES.items():
        assert (f"id='value-{vid}'" in block) == (spec.figure == "fig3_3b"), vid


def test_values_without_a_figure_and_symbolic_checks_are_collapsed_in_their_chapter():
    html = render_index(_summary())
    chapter1 = html[html.index("id='chapter1'"):html.index("id='chapter2'")]
    details = chapter1[chapter1.index("<details"):chapter1.index("</details>")]
    assert "id='value-ch1_V_13'" in details and "a = b" in details
    assert "c = d" in html[html.index("id='chapter3'"):]
    assert chapter_of_value(_value("ch1_G_11")) == 1 and chapter_of_value(_value("tau_g_star")) == 3


def test_no_external_resources_scripts_or_broken_anchors():
    p = page(_summary())
    assert "script" not in p.tags and "link" not in p.tags
    for url in p.urls:
        assert not re.match(r"[a-z]+://|//", url), url
        if url.startswith("#"):
            assert url[1:] in p.order, url


def test_a_figure_that_failed_is_reported_in_its_place():
    figures = [_figure("fig3_3b", status="failed"), _figure(HEADLINE_FIGURE, status="failed")]
    html = render_index(_summary(figures=figures))
    assert html.count("NumericalFailure: boom") >= 2
    assert "fig3_3b.png" not in html


@pytest.mark.parametrize("width", [1200, 390])
def test_layout_rules_for_wide_and_phone_screens(width):
    html = render_index(_summary())
    assert "name='viewport'" in html and "max-width:100%" in html
    assert "@media (max-width:820px)" in html   # the headline grid becomes one column on phones


def test_headline_counts_agreement_per_kind_of_reference():
    values = [_value(v) for v in VALUES]
    values[[v["id"] for v in values].index("y_star")]["agrees"] = False
    html = render_index(_summary(values))
    printed = sum(1 for s in VALUES.values() if s.headline and s.source == "printed")
    closed = sum(1 for s in VALUES.values() if s.headline and s.source == "closed_form")
    assert f"Ours agree with {printed - 1} of {printed} numbers printed in the thesis and {closed} of {closed} " \
           "closed forms of the thesis, evaluated" in html
