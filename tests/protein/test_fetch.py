"""Downloads: validated, HTTPS only, atomic, size-capped; offline and missing entries."""

import io
import os
import urllib.error

import pytest

from foldpath.cli import main
from foldpath.errors import FetchError
from foldpath.protein import fetch as F


# ------------------------------------------------------------------ downloads


class _Resp(io.BytesIO):
    def __enter__(self):
        return self

    def __exit__(self, *a):
        return False


def test_download_validated_https_atomic_capped(tmp_path, monkeypatch, data_dir):
    monkeypatch.setenv("FOLDPATH_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("FOLDPATH_OFFLINE", raising=False)
    calls = []
    body = (data_dir / "1UBQ.pdb").read_bytes()

    def fake(req, timeout):
        calls.append((req.full_url, timeout))
        return _Resp(body)

    monkeypatch.setattr(F.urllib.request, "urlopen", fake)
    from foldpath.errors import FoldpathError

    with pytest.raises(FoldpathError, match="file not found"):
        F.resolve("no/such/1abc.pdb")  # not a file, not an ID: no download attempted
    with pytest.raises(FetchError):
        F.download("ABCD")  # IDs start with a digit
    assert calls == []
    path = F.resolve("9UBQ")
    assert calls[0][0] == "https://files.rcsb.org/download/9UBQ.pdb" and calls[0][1] == F.TIMEOUT
    assert path == tmp_path / "cache" / "9UBQ.pdb" and path.read_bytes() == body
    assert not [f for f in (tmp_path / "cache").iterdir() if f.name.endswith(".part")]
    umask = os.umask(0o022)
    os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask  # an ordinary file, not mkstemp's 0600
    assert F.resolve("9UBQ") == path and len(calls) == 1  # the cache answers next time
    monkeypatch.setattr(F, "MAX_BYTES", 100)
    with pytest.raises(FetchError, match="larger"):
        F.download("8UBQ")
    assert not (tmp_path / "cache" / "8UBQ.pdb").exists()
    assert not [f for f in (tmp_path / "cache").iterdir() if f.name.endswith(".part")]


@pytest.mark.integration
def test_download_offline_and_missing(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("FOLDPATH_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("FOLDPATH_OFFLINE", raising=False)

    def offline(req, timeout):
        raise urllib.error.URLError("Name or service not known")

    monkeypatch.setattr(F.urllib.request, "urlopen", offline)
    code = main(["fold", "7ABC", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and "offline" in err and len(err.strip().splitlines()) == 1

    def missing(req, timeout):
        raise urllib.error.HTTPError(req.full_url, 404, "Not Found", {}, None)

    monkeypatch.setattr(F.urllib.request, "urlopen", missing)
    with pytest.raises(FetchError, match="404"):
        F.download("7ABC")
    assert not (tmp_path / "cache").exists() or not list((tmp_path / "cache").iterdir())


@pytest.mark.parametrize("value, off", [("1", True), ("yes", True), ("0", False),
                                        ("false", False), ("", False), (" No ", False)])
def test_offline_is_on_only_for_a_value_that_says_so(monkeypatch, value, off):
    from foldpath.protein.fetch import offline

    monkeypatch.setenv("FOLDPATH_OFFLINE", value)
    assert offline() is off
