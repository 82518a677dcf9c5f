"""Logging: the file is written, levels filter, rotation, and bad-data warnings once each."""

from __future__ import annotations

import logging

import pytest

from game.engine import log as game_log
from game.engine.log import parse_level, reset_bad_data_warnings, setup_logging, shutdown_logging, warn_bad_data


@pytest.fixture(autouse=True)
def clean():
    reset_bad_data_warnings()
    yield
    shutdown_logging()
    reset_bad_data_warnings()


def test_log_file_in_the_state_dir_gets_debug(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("SWEETWATER_STATE_DIR", str(tmp_path / "state"))
    path = setup_logging(console_level="warning")
    assert path == tmp_path / "state" / "sweetwater.log"
    logging.getLogger("game.test").debug("detail for the file")
    logging.getLogger("game.test").warning("seen everywhere")
    shutdown_logging()
    text = path.read_text()
    assert "DEBUG" in text and "detail for the file" in text and "game.test: seen everywhere" in text
    err = capsys.readouterr().err
    assert "seen everywhere" in err and "detail for the file" not in err


def test_console_level_from_the_flag(tmp_path, capsys):
    setup_logging(console_level="info", log_file=False)
    logging.getLogger("game.x").info("an info line")
    logging.getLogger("game.x").debug("a debug line")
    err = capsys.readouterr().err
    assert "INFO game.x: an info line" in err and "a debug line" not in err


def test_explicit_file_and_level(tmp_path):
    path = setup_logging(console=False, log_file=tmp_path / "a" / "game.engine.log", file_level="error")
    logging.getLogger("game.y").warning("not kept")
    logging.getLogger("game.y").error("kept")
    shutdown_logging()
    text = path.read_text()
    assert "kept" in text and "not kept" not in text


def test_log_rotates(tmp_path, monkeypatch):
    monkeypatch.setattr(game_log, "MAX_BYTES", 400)
    path = setup_logging(console=False, log_file=tmp_path / "r.log")
    for i in range(40):
        logging.getLogger("game.r").info("line %d with some padding text", i)
    shutdown_logging()
    assert (tmp_path / "r.log.1").exists() and path.stat().st_size <= 400
    assert not (tmp_path / f"r.log.{game_log.BACKUPS + 1}").exists()


def test_unopenable_log_file_is_reported_not_raised(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert setup_logging(log_file=blocker / "sub" / "g.log") is None
    assert "no log file" in capsys.readouterr().err


def test_setup_twice_does_not_duplicate_output(capsys):
    setup_logging(log_file=False)
    setup_logging(log_file=False)
    logging.getLogger("game.z").warning("once")
    assert capsys.readouterr().err.count("once") == 1


def test_bad_data_warning_once_per_message(caplog):
    with caplog.at_level(logging.WARNING):
        assert warn_bad_data("level1: door without a key name") is True
        assert warn_bad_data("level1: door without a key name") is False
        assert warn_bad_data("level1: pickup of unknown item") is True
    assert caplog.text.count("door without a key name") == 1
    assert [r.name for r in caplog.records] == ["game.data", "game.data"]
    reset_bad_data_warnings()
    assert warn_bad_data("level1: door without a key name", "game.gameplay.level") is True


def test_parse_level():
    assert parse_level("INFO") == logging.INFO and parse_level(10) == 10
    with pytest.raises(ValueError, match="choose from"):
        parse_level("loud")
