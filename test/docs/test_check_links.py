#!/usr/bin/python3
"""The link checker (test/docs/check_links.py) on a tree of its own: it must find exactly the broken links.

The tree holds a good link of every kind, a missing file, a bad anchor on another page and on the same page, a
repeated heading (its -1 anchor good, a -2 that does not exist), a missing image, an undefined and a broken
reference, links in code that are not links, and a README longer than the limit. Run with /usr/bin/python3.
"""
import importlib.util
import os
import subprocess
import sys
import tempfile
import unittest

CHECKER = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'check_links.py')
spec = importlib.util.spec_from_file_location('check_links', CHECKER)
check_links = importlib.util.module_from_spec(spec)
spec.loader.exec_module(check_links)

README = '''# Tree

Good: [guide](docs/guide.md), [a section](docs/guide.md#setup-step-1), [the first repeat](docs/guide.md#notes-1),
[here](#tree), [a folder](docs/), ![a picture](docs/images/p.png), [web](https://example.org/none#x),
[mail](mailto:a@b.c), [a source line](src/code.py#L3), [by reference][guide ref], [guide ref][].

Broken: [missing](docs/missing.md), [bad anchor](docs/guide.md#no-such-section),
[second repeat](docs/guide.md#notes-2), ![missing picture](docs/images/none.png),
[undefined][nowhere], [broken reference][bad ref], [same page](#nothing-here), [ftp](ftp://example.org/x).

Not links: `[code](docs/missing.md)` and

```
[fenced](docs/missing.md)
```

[guide ref]: docs/guide.md#notes
[bad ref]: docs/absent.md
'''

GUIDE = '''# Guide

## Setup: step 1

## Notes

```bash
# Not a heading
```

## Notes

Back to [the README](../README.md#tree) and [its missing part](../README.md#gone).
'''

EXPECTED = [
    ('README.md', 7, 'docs/missing.md', 'no such file'),
    ('README.md', 7, 'docs/guide.md#no-such-section', 'no heading with the anchor #no-such-section'),
    ('README.md', 8, 'docs/guide.md#notes-2', 'no heading with the anchor #notes-2'),
    ('README.md', 8, 'docs/images/none.png', 'no such file'),
    ('README.md', 9, '[nowhere]', 'reference not defined'),
    ('README.md', 9, '#nothing-here', 'no heading with the anchor #nothing-here'),
    ('README.md', 9, 'ftp://example.org/x', 'not a relative one'),
    ('README.md', 18, 'docs/absent.md', 'no such file'),
    ('docs/guide.md', 13, '../README.md#gone', 'no heading with the anchor #gone'),
]


def write(root, path, text):
    path = os.path.join(root, path)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, 'w', encoding='utf-8') as f:
        f.write(text)


class CheckLinksTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.root = self.tmp.name
        write(self.root, 'README.md', README)
        write(self.root, 'docs/guide.md', GUIDE)
        write(self.root, 'docs/images/p.png', 'not really a PNG')
        write(self.root, 'src/code.py', 'x = 1\n')

    def tearDown(self):
        self.tmp.cleanup()

    def assertFindings(self, findings, expected):
        got = [(f.file, f.line, f.target) for f in findings]
        self.assertEqual(got, [e[:3] for e in expected], '\n'.join(map(str, findings)))
        for finding, e in zip(findings, expected):
            self.assertIn(e[3], finding.why)

    def test_finds_exactly_the_broken_links(self):
        findings, links, pages = check_links.check(self.root)
        self.assertFindings(findings, EXPECTED)
        self.assertEqual(pages, 2)

    def test_readme_length(self):
        findings, _, _ = check_links.check(self.root, max_readme_lines=10)
        self.assertIn(('README.md', 11, '(length)'), [(f.file, f.line, f.target) for f in findings])
        length = [f for f in findings if f.target == '(length)'][0]
        self.assertIn('%d lines, more than the 10 allowed' % len(README.splitlines()), length.why)

    def test_a_tree_without_problems_passes(self):
        write(self.root, 'README.md', '# Tree\n\nSee [the guide](docs/guide.md#notes-1).\n')
        write(self.root, 'docs/guide.md', GUIDE.replace('[its missing part](../README.md#gone)', 'it'))
        findings, links, _ = check_links.check(self.root)
        self.assertEqual(findings, [])
        self.assertEqual(links, 2)

    def test_github_anchors(self):
        slug = check_links.github_slug
        self.assertEqual(slug('Printing a target: `make_target`'), 'printing-a-target-make_target')
        self.assertEqual(slug('Offline: `handeye_from_bag --images`'), 'offline-handeye_from_bag---images')
        self.assertEqual(slug('Stereo cameras (Algorithm 2)'), 'stereo-cameras-algorithm-2')
        self.assertEqual(slug('Tsai–Lenz & Park'), 'tsailenz--park')
        self.assertEqual(slug('The [linked](x.md) part'), 'the-linked-part')
        anchors = check_links.anchors_of('# A\n\n## A\n\n## A\n\nB\n---\n\n<a name="here"></a>\n')
        self.assertEqual(anchors, {'a', 'a-1', 'a-2', 'b', 'here'})

    def test_command_line(self):
        run = subprocess.run([sys.executable, CHECKER, self.root], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             universal_newlines=True)
        self.assertEqual(run.returncode, 1, run.stderr)
        lines = run.stdout.splitlines()
        self.assertEqual(len(lines), len(EXPECTED))
        self.assertTrue(lines[0].startswith('README.md:7: docs/missing.md: no such file'), lines[0])
        self.assertIn('9 problems', run.stderr)
        write(self.root, 'README.md', '# Tree\n')
        write(self.root, 'docs/guide.md', '# Guide\n')
        run = subprocess.run([sys.executable, CHECKER, self.root], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             universal_newlines=True)
        self.assertEqual((run.returncode, run.stdout), (0, ''), run.stderr)
        run = subprocess.run([sys.executable, CHECKER, os.path.join(self.root, 'none')], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, universal_newlines=True)
        self.assertEqual(run.returncode, 2, run.stderr)


if __name__ == '__main__':
    unittest.main()
