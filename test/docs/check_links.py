#!/usr/bin/python3
"""check_links: every Markdown link and image of the README and docs/ points at something that exists.

Reads ROOT/README.md and every ROOT/docs/**/*.md and checks each link and image in them: inline ones
([text](target), ![alt](target)), reference-style ones ([text][label], [label][], and the targets of the
[label]: target definitions) and the href and src of <a> and <img> tags. A relative target must exist (relative to
the page, or to ROOT when it starts with /) and stay inside ROOT; a #fragment, on the same page (#anchor) or on
another Markdown page (page.md#anchor), must be the anchor of one of that page's headings under GitHub's rules:
the heading's text lowercased, every character that is not a letter, a digit, a space, '-' or '_' dropped, each
space turned into '-', and a heading whose anchor is already taken numbered -1, -2, ... in order (an <a name> or
id="..." counts as an anchor too). Fragments of files that are not Markdown (source line anchors) are not checked.
Links in code blocks and code spans are not links. http(s) and mailto links are skipped (never fetched); any other
URL scheme is reported. README.md must also be at most --max-readme-lines lines long.

Prints each broken link as FILE:LINE: TARGET: WHY (FILE relative to ROOT) and a summary line on stderr.
Exit status: 0 when every link is good, 1 when one is broken or the README is too long, 2 on a usage error.
"""
import argparse
import collections
import difflib
import os
import re
import sys
import urllib.parse

Finding = collections.namedtuple('Finding', 'file line target why')

SKIPPED_SCHEMES = ('http', 'https', 'mailto')
MARKDOWN_EXTENSIONS = ('.md', '.markdown')
FENCE = re.compile(r'^ {0,3}(`{3,}|~{3,})(.*)$')
ATX_HEADING = re.compile(r'^ {0,3}(#{1,6})(?:[ \t]+(.*?))?[ \t]*$')
SETEXT_UNDERLINE = re.compile(r'^ {0,3}(=+|-+)[ \t]*$')
DEFINITION = re.compile(r'^ {0,3}\[((?:[^\]\\]|\\.)+)\]:[ \t]*(<[^>\n]*>|\S+)')
HTML_ANCHOR = re.compile(r'<a\b[^>]*?\bname\s*=\s*["\']([^"\']*)["\']|\bid\s*=\s*["\']([^"\']*)["\']', re.I)
HTML_TARGET = re.compile(r'<(?:a|img)\b[^>]*?\b(?:href|src)\s*=\s*["\']([^"\']*)["\']', re.I)
SCHEME = re.compile(r'^([A-Za-z][A-Za-z0-9+.-]*):')


def default_root():
    return os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))


def blank(text, start, end):
    """text with [start, end) replaced by spaces, its newlines kept (so that offsets and lines stay put)."""
    return text[:start] + re.sub(r'[^\n]', ' ', text[start:end]) + text[end:]


def without_code(text):
    """The page with its fenced code blocks and its code spans blanked out, and the lines that were fences."""
    lines = text.split('\n')
    fence = None
    code_lines = set()
    for i, line in enumerate(lines):
        m = FENCE.match(line)
        if fence is None:
            if m and not (m.group(1)[0] == '`' and '`' in m.group(2)):
                fence = m.group(1)
                code_lines.add(i)
        else:
            code_lines.add(i)
            if m and m.group(1)[0] == fence[0] and len(m.group(1)) >= len(fence) and not m.group(2).strip():
                fence = None
    out = [' ' * len(line) if i in code_lines else line for i, line in enumerate(lines)]
    text = '\n'.join(out)
    # Code spans: a run of backticks up to the next run of the same length, within one paragraph.
    for para in re.finditer(r'(?:[^\n]*\S[^\n]*\n?)+', text):
        start = para.start()
        chunk = para.group(0)
        pos = 0
        while True:
            m = re.compile(r'(?<!`)(`+)(?!`)').search(chunk, pos)
            if not m:
                break
            close = re.compile(r'(?<!`)' + m.group(1) + r'(?!`)').search(chunk, m.end())
            if not close:
                pos = m.end()
                continue
            chunk = blank(chunk, m.start(), close.end())
            pos = close.end()
        text = text[:start] + chunk + text[start + len(chunk):]
    return text, code_lines


def strip_inline(text):
    """A heading's text as GitHub renders it: images and links by their text, tags and code marks dropped."""
    text = re.sub(r'!\[([^\]]*)\]\([^)]*\)', r'\1', text)
    text = re.sub(r'\[([^\]]*)\]\([^)]*\)', r'\1', text)
    text = re.sub(r'\[([^\]]*)\]\[[^\]]*\]', r'\1', text)
    text = re.sub(r'<[^>]+>', '', text)
    return text


def github_slug(heading):
    """The anchor GitHub gives a heading (before duplicates are numbered)."""
    text = strip_inline(heading).strip().lower()
    text = re.sub(r'[^\w\- ]', '', text)
    return text.replace(' ', '-')


def anchors_of(text):
    """Every anchor of a Markdown page: its headings' (numbered as GitHub numbers repeats) and its HTML ones."""
    lines = text.split('\n')
    clean, code_lines = without_code(text)
    anchors = set()
    counts = {}

    def add(heading):
        slug = github_slug(heading)
        n = counts.get(slug, 0)
        anchor = slug if n == 0 else '%s-%d' % (slug, n)
        while anchor in anchors:  # a numbered anchor already taken by a heading of that very text
            n += 1
            anchor = '%s-%d' % (slug, n)
        counts[slug] = n + 1
        anchors.add(anchor)

    for i, line in enumerate(lines):
        if i in code_lines:
            continue
        m = ATX_HEADING.match(line)
        if m:
            add(re.sub(r'(^|[ \t]+)#+[ \t]*$', '', m.group(2) or ''))
        elif (i + 1 < len(lines) and i + 1 not in code_lines and SETEXT_UNDERLINE.match(lines[i + 1])
              and line.strip() and not re.match(r'^ {0,3}([-*+>|]|\d+[.)]([ \t]|$))', line)):
            add(line.strip())
    for m in HTML_ANCHOR.finditer(clean):
        anchors.add(m.group(1) if m.group(1) is not None else m.group(2))
    return anchors


def normalise_label(label):
    return re.sub(r'\s+', ' ', label.strip()).lower()


def matching_open(text, close):
    """Index of the '[' that the ']' at close ends, or -1."""
    depth = 0
    i = close
    while i >= 0:
        c = text[i]
        escaped = i > 0 and text[i - 1] == '\\'
        if c == ']' and not escaped:
            depth += 1
        elif c == '[' and not escaped:
            depth -= 1
            if depth == 0:
                return i
        elif c == '\n' and i > 0 and text[i - 1] == '\n':
            return -1
        i -= 1
    return -1


def inline_destination(text, start):
    """The destination of an inline link whose '(' is at start - 1, or None when it is not a link."""
    i = start
    while i < len(text) and text[i] in ' \t\n':
        i += 1
    if i < len(text) and text[i] == '<':
        end = text.find('>', i)
        if end < 0 or '\n' in text[i:end]:
            return None
        return text[i + 1:end]
    depth = 0
    j = i
    while j < len(text):
        c = text[j]
        if c == '\\' and j + 1 < len(text):
            j += 2
            continue
        if c in ' \t\n':
            break
        if c == '(':
            depth += 1
        elif c == ')':
            if depth == 0:
                break
            depth -= 1
        j += 1
    if j >= len(text):
        return None
    return text[i:j]


def links_of(text):
    """(line, target) of every link and image of a page, and its reference problems as (line, target, why)."""
    clean, _ = without_code(text)
    line_of = lambda offset: clean.count('\n', 0, offset) + 1  # noqa: E731
    links = []
    problems = []
    definitions = {}
    for m in re.finditer(r'(?m)' + DEFINITION.pattern, clean):
        label = normalise_label(m.group(1))
        target = m.group(2)[1:-1] if m.group(2).startswith('<') else m.group(2)
        definitions.setdefault(label, target)
        links.append((line_of(m.start()), target))
    definition_lines = {line_of(m.start()) for m in re.finditer(r'(?m)' + DEFINITION.pattern, clean)}
    for m in re.finditer(r'(?<!\\)\]\(', clean):
        if matching_open(clean, m.start()) < 0:
            continue
        target = inline_destination(clean, m.end())
        if target is not None:
            links.append((line_of(m.start()), target))
    for m in re.finditer(r'(?<!\\)\]\[((?:[^\]\\\n]|\\.)*)\]', clean):
        opening = matching_open(clean, m.start())
        if opening < 0 or line_of(m.start()) in definition_lines:
            continue
        label = m.group(1) if m.group(1).strip() else clean[opening + 1:m.start()]
        if normalise_label(label) not in definitions:
            problems.append((line_of(m.start()), '[%s]' % label.strip(), 'reference not defined'))
    for m in HTML_TARGET.finditer(clean):
        links.append((line_of(m.start()), m.group(1)))
    return links, problems


class Checker:
    def __init__(self, root):
        self.root = os.path.abspath(root)
        self._anchors = {}

    def relative(self, path):
        return os.path.relpath(path, self.root).replace(os.sep, '/')

    def anchors(self, path):
        if path not in self._anchors:
            with open(path, encoding='utf-8') as f:
                self._anchors[path] = anchors_of(f.read())
        return self._anchors[path]

    def check_target(self, page, target):
        """Why target, linked from page, is broken, or None when it is good or not checked."""
        target = target.strip()
        scheme = SCHEME.match(target)
        if scheme:
            if scheme.group(1).lower() in SKIPPED_SCHEMES:
                return None
            return 'a %s: link, not a relative one (only http, https and mailto are skipped)' % scheme.group(1)
        if target.startswith('//'):
            return None
        path, _, fragment = target.partition('#')
        path = urllib.parse.unquote(path.split('?', 1)[0])
        fragment = urllib.parse.unquote(fragment)
        if not path:
            resolved = page
        elif path.startswith('/'):
            resolved = os.path.join(self.root, path.lstrip('/'))
        else:
            resolved = os.path.join(os.path.dirname(page), path)
        resolved = os.path.normpath(resolved)  # not realpath: the workspace's copy is a folder of links
        if resolved != self.root and not resolved.startswith(self.root + os.sep):
            return 'outside the repository'
        if not os.path.exists(resolved):
            return 'no such file or directory: %s' % self.relative(resolved)
        if not fragment or not resolved.lower().endswith(MARKDOWN_EXTENSIONS) or not os.path.isfile(resolved):
            return None
        anchors = self.anchors(resolved)
        if fragment in anchors:
            return None
        why = 'no heading with the anchor #%s in %s' % (fragment, self.relative(resolved))
        close = difflib.get_close_matches(fragment, sorted(anchors), n=1)
        return why + (' (did you mean #%s?)' % close[0] if close else '')

    def check_page(self, page):
        with open(page, encoding='utf-8') as f:
            text = f.read()
        links, problems = links_of(text)
        findings = [Finding(self.relative(page), line, target, why) for line, target, why in problems]
        for line, target in links:
            why = self.check_target(page, target)
            if why:
                findings.append(Finding(self.relative(page), line, target, why))
        return findings, len(links)


def pages(root):
    found = []
    readme = os.path.join(root, 'README.md')
    if os.path.isfile(readme):
        found.append(readme)
    for directory, subdirs, files in os.walk(os.path.join(root, 'docs')):
        subdirs[:] = sorted(d for d in subdirs if not d.startswith('.'))
        found.extend(os.path.join(directory, f) for f in sorted(files) if f.lower().endswith(MARKDOWN_EXTENSIONS))
    return found


def check(root, max_readme_lines=360):
    """Every broken link of ROOT's README.md and docs/, and the README's length: (findings, links, pages)."""
    checker = Checker(root)
    findings = []
    count = 0
    files = pages(checker.root)
    for page in files:
        page_findings, page_links = checker.check_page(page)
        findings.extend(page_findings)
        count += page_links
    readme = os.path.join(checker.root, 'README.md')
    if not os.path.isfile(readme):
        findings.append(Finding('README.md', 0, '(missing)', 'no README.md'))
    else:
        with open(readme, encoding='utf-8') as f:
            lines = len(f.read().splitlines())
        if lines > max_readme_lines:
            why = '%d lines, more than the %d allowed (--max-readme-lines)' % (lines, max_readme_lines)
            findings.append(Finding('README.md', max_readme_lines + 1, '(length)', why))
    findings.sort(key=lambda x: (x.file, x.line))
    return findings, count, len(files)


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog='check_links.py', description=__doc__.split('\n\n', 1)[1],
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('root', nargs='?', default=default_root(),
                        help='the package root, holding README.md and docs/ (default: %(default)s)')
    parser.add_argument('--max-readme-lines', type=int, default=360, metavar='N',
                        help='the README\'s largest length in lines (default: %(default)s)')
    args = parser.parse_args(argv)
    if not os.path.isdir(args.root):
        parser.error('%s is not a directory' % args.root)
    if args.max_readme_lines < 0:
        parser.error('--max-readme-lines must not be negative')
    findings, links, files = check(args.root, args.max_readme_lines)
    for f in findings:
        print('%s:%d: %s: %s' % (f.file, f.line, f.target, f.why))
    sys.stderr.write('check_links: %d links in %d pages, %d problems\n' % (links, files, len(findings)))
    return 1 if findings else 0


if __name__ == '__main__':
    sys.exit(main())
