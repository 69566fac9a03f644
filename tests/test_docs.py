"""The reviewer's pages: paper/errata.md is a reference (contents, summary table, entries in numeric order, every
cited entry exists), CITATION.cff names the paper, and the README keeps its order."""
import re

from runs.paths import REPO_ROOT

ERRATA = (REPO_ROOT / "paper" / "errata.md").read_text()


def entry_numbers(text: str) -> list[int]:
    return [int(n) for n in re.findall(r"^### E(\d+)\.", text, re.M)]


def test_errata_entries_are_numbered_one_to_n_in_order():
    numbers = entry_numbers(ERRATA)
    assert numbers == list(range(1, len(numbers) + 1))


def test_every_errata_entry_has_an_anchor_a_summary_row_and_a_contents_link():
    summary = ERRATA[ERRATA.index("## Summary"):ERRATA.index("## Sec.")]
    contents = ERRATA[ERRATA.index("## Contents"):ERRATA.index("## Summary")]
    for n in entry_numbers(ERRATA):
        assert f'<a id="e{n}"></a>\n### E{n}.' in ERRATA, f"E{n} has no anchor"
        assert f"| [E{n}](#e{n}) |" in summary, f"E{n} has no summary row"
        assert f"(#e{n})" in contents, f"E{n} is not in the contents"
    for anchor in re.findall(r"\]\(#([a-z0-9-]+)\)", ERRATA):
        assert f'<a id="{anchor}"></a>' in ERRATA, f"link to a missing anchor #{anchor}"


def test_every_erratum_cited_elsewhere_exists():
    known = set(entry_numbers(ERRATA))
    files = [*REPO_ROOT.glob("src/**/*.py"), REPO_ROOT / "README.md", *REPO_ROOT.glob("paper/*.md"),
             REPO_ROOT / "data" / "README.md", *REPO_ROOT.glob("notebooks/*.ipynb")]
    for path in files:
        for n in re.findall(r"errat(?:a|um)(?:\.md)?,? E(\d+)", path.read_text()):
            assert int(n) in known, f"{path.name} cites E{n}, which paper/errata.md does not have"


def test_citation_names_the_paper_with_authors_venue_and_year():
    """The paper's authors in the order of the first author's publication list (Y Peng, G Chen, M Zhang), IJCNN
    2020: the source CITATION.cff names."""
    text = (REPO_ROOT / "CITATION.cff").read_text()
    block = text[text.index("preferred-citation:"):]
    assert 'title: "Effective Linear Policy Gradient Search through Primal-Dual Approximation"' in block
    assert re.findall(r'family-names: "(\w+)"', block) == ["Peng", "Chen", "Zhang"]
    assert re.search(r"collection-title: .+\(IJCNN\)", block) and "year: 2020" in block


def test_the_front_page_follows_the_reviewers_order():
    headings = re.findall(r"^## (.+)$", (REPO_ROOT / "README.md").read_text(), re.M)
    order = ["The two commands", "Results", "Rerun and check one cell", "Where each part of the paper lives",
             "Citation"]
    positions = [next(i for i, h in enumerate(headings) if h.startswith(name)) for name in order]
    assert positions == sorted(positions), headings


PAGES_WITH_LINKS = ("README.md", "paper/REPORT.md", "paper/claims_detail.md", "paper/errata.md",
                    "paper/authors_code.md", "tests/README.md", "data/README.md")
"""The hand-written and generated pages whose relative links must lead somewhere."""


def test_every_relative_link_of_the_pages_resolves():
    """A Markdown link or image to a path inside the repository names a file that exists (after a file moves, its
    links do not dangle); web links and in-page anchors are not followed."""
    dangling = []
    for page in PAGES_WITH_LINKS:
        path = REPO_ROOT / page
        for target in re.findall(r"\]\(([^)\s]+)\)", path.read_text()):
            target = target.split("#", 1)[0]
            if not target or re.match(r"[a-z]+:", target):
                continue
            if not (path.parent / target).exists():
                dangling.append(f"{page} -> {target}")
    assert not dangling, dangling


def test_no_page_uses_the_retired_word_consistent():
    """"consistent" once meant "no difference detected" on these pages, whatever the test could detect: it is retired
    (the verdict words carry their size; an erratum's coherent form is "corrected"), on every page a reader opens,
    generated or written, and in the notebooks."""
    pages = [*PAGES_WITH_LINKS, *(str(p.relative_to(REPO_ROOT)) for p in (REPO_ROOT / "paper" / "tables").glob("*.md")),
             *(str(p.relative_to(REPO_ROOT)) for p in (REPO_ROOT / "notebooks").glob("*.ipynb"))]
    using = [page for page in pages if re.search(r"consistent", (REPO_ROOT / page).read_text(), re.IGNORECASE)]
    assert not using, using
