"""Every public name of ``vffs_mj`` and ``vffs_mj.panel`` has a numpydoc docstring (issue #24).

numpydoc's own validator (``numpydoc.validate.validate``) checks each function and class named in
``vffs_mj.__all__`` and ``vffs_mj.panel.__all__`` for the codes in ``CODES``; each public method
and property that a class of the package defines is checked for ``MEMBER_CODES``. The test fails
with one line per offence: the object's import path, the code and numpydoc's message.
"""

import ast
import functools
import inspect
import io

import pytest

numpydoc_validate = pytest.importorskip("numpydoc.validate")

import vffs_mj  # noqa: E402
import vffs_mj.panel  # noqa: E402

CODES = {
    "GL08",  # the object has no docstring
    "SS01",  # no summary
    "SS03",  # the summary does not end with a period
    "SS06",  # the summary spans more than one line
    "PR01",  # a parameter is not documented
    "PR02",  # a documented parameter does not exist
    "PR07",  # a parameter has no description
    "RT01",  # no Returns section where the function returns something (functions only)
}
"""The codes checked on every public function and class."""

MEMBER_CODES = {"GL08", "SS01"}
"""The codes checked on each public method and property of a package class."""

SKIP_NAMES = {"__version__"}


def _public_objects():
    """(import path, object) of every public function and class, each once."""
    seen = {}
    for module in (vffs_mj, vffs_mj.panel):
        for name in module.__all__:
            if name.startswith("_") or name in SKIP_NAMES:
                continue
            obj = getattr(module, name)
            if not (inspect.isclass(obj) or inspect.isfunction(obj)):
                continue  # constants, dicts, subpackages
            path = f"{obj.__module__}.{obj.__qualname__}"
            seen.setdefault(path, obj)
    return seen


def _members(cls):
    """Import paths of the public methods and properties that ``cls`` and its vffs_mj bases define."""
    found = {}
    for klass in cls.__mro__:
        if not klass.__module__.startswith("vffs_mj"):
            continue
        for name, member in vars(klass).items():
            if name.startswith("_") or name in found:
                continue
            if isinstance(member, (staticmethod, classmethod)):
                member = member.__func__
            if not (inspect.isfunction(member) or isinstance(member, (property, functools.cached_property))):
                continue
            if isinstance(member, property) and member.fget.__name__ == "<lambda>":
                continue  # a property(lambda ...) has no source for numpydoc and no docstring to give
            # the path through the class at hand, so that an inherited member is found there
            found[name] = f"{cls.__module__}.{cls.__qualname__}.{name}"
    return sorted(found.values())


def _offences(path, codes):
    """numpydoc's errors of ``path`` whose code is in ``codes``, one line each."""
    out = []
    for code, message in numpydoc_validate.validate(path)["errors"]:
        if code not in codes:
            continue
        if code == "PR01":
            # a private keyword (``_targets``) is no part of the interface: not asked for
            named = ast.literal_eval(message.split(" not documented")[0][len("Parameters "):])
            missing = {name for name in named if not name.lstrip("*").startswith("_")}
            if not missing:
                continue
            message = f"Parameters {sorted(missing)} not documented"
        out.append(f"{path}: {code} {message}")
    return out


_public = functools.cache(_public_objects)


def test_enumeration_covers_the_api():
    """The enumeration finds the package's functions and classes (a broken one would pass silently)."""
    public = _public()
    assert "vffs_mj.params.Params" in public
    assert "vffs_mj.panel.material.from_shore" in public
    assert len(public) > 60
    assert "vffs_mj.params.Params.preset" in _members(vffs_mj.Params)


def test_public_docstrings():
    """Every public function and class, and their public methods and properties, pass the checks."""
    offences = []
    for path, obj in sorted(_public().items()):
        codes = CODES - {"RT01"} if inspect.isclass(obj) else CODES
        if getattr(obj, "_is_protocol", False):
            codes = codes - {"PR01", "PR02"}  # a typing.Protocol is never constructed: no parameters
        offences += _offences(path, codes)
        if inspect.isclass(obj):
            for member in _members(obj):
                offences += _offences(member, MEMBER_CODES)
    assert not offences, f"{len(offences)} docstring offences:\n" + "\n".join(offences)


def test_docstrings_are_restructuredtext():
    """numpydoc's rendering of every public docstring parses as reStructuredText without a warning.

    Sphinx builds the reference with warnings as errors; this finds the usual slips sooner: ``|x|``
    (a substitution reference), a lone ``*`` (emphasis), a list without a blank line before it.
    Sphinx's roles (``:func:`` and the like) are stood in for by a literal.
    """
    docutils_core = pytest.importorskip("docutils.core")
    from docutils import nodes
    from docutils.parsers.rst import Directive, directives, roles
    from numpydoc.docscrape_sphinx import get_doc_object

    def literal_role(name, rawtext, text, lineno, inliner, options=None, content=None):
        return [nodes.literal(rawtext, text)], []

    class SeeAlso(Directive):  # Sphinx's, which numpydoc writes for "See Also": its content is checked
        has_content = True

        def run(self):
            box = nodes.container()
            self.state.nested_parse(self.content, self.content_offset, box)
            return [box]

    for role in ("func", "class", "meth", "mod", "data", "attr", "obj", "exc", "ref"):
        roles.register_local_role(role, literal_role)
    directives.register_directive("seealso", SeeAlso)
    offences = []
    for path, obj in sorted(_public().items()):
        targets = [(path, obj)]
        if inspect.isclass(obj):
            targets += [(m, numpydoc_validate.Validator._load_obj(m)) for m in _members(obj)]
        for where, target in targets:
            target = getattr(target, "fget", None) or getattr(target, "func", None) or target
            what = "class" if inspect.isclass(target) else "function"
            text = str(get_doc_object(target, what=what, config={"show_class_members": False}))
            report = io.StringIO()
            docutils_core.publish_doctree(text, settings_overrides={"report_level": 2, "halt_level": 5,
                                                                    "warning_stream": report})
            offences += [f"{where}: {line}" for line in report.getvalue().splitlines() if "(WARNING" in line
                         or "(ERROR" in line or "(SEVERE" in line]
    assert not offences, f"{len(offences)} reStructuredText problems:\n" + "\n".join(offences)
