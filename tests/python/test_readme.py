# The README's Python section runs as written and prints what the README shows.
import contextlib
import io
import os
import re


def section_blocks(readme, heading):
    text = readme.split(heading, 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```(\w*)\n(.*?)```", text, re.S)


def test_the_readme_python_section_prints_what_it_shows(source_dir, tmp_path):
    blocks = section_blocks((source_dir / "README.md").read_text(), "\n## Python\n")
    code = [body for lang, body in blocks if lang == "python"][0]
    shown = [body for lang, body in blocks if lang == ""][0]
    os.symlink(source_dir / "graphs", tmp_path / "graphs")
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(compile(code, "README.md", "exec"), {})
    assert printed.getvalue() == shown
