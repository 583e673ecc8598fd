"""``rlzero serve``: the local web page over the committed artefacts of one or more domains."""

from __future__ import annotations

from pathlib import Path

import typer

from ..cli_common import check_domain, fail


def serve(
    domains: list[str] = typer.Option([], "--domain", help="domain to serve (repeatable; default: every "
                                                          "domain whose artefacts exist)"),
    host: str = typer.Option("127.0.0.1", help="address to bind; 127.0.0.1 keeps the page on this machine"),
    port: int = typer.Option(7860),
    max_upload_mb: float = typer.Option(50.0, help="largest video upload accepted (413 above)"),
    max_frames: int = typer.Option(256, help="most frames a video upload may have"),
    outputs: Path = typer.Option(None, help="folder for request outputs (default: a new temporary folder)"),
    seed: int = typer.Option(0, help="seed of the behaviour rollouts"),
    keep_outputs: int = typer.Option(100, help="request folders kept; older ones are deleted (0: keep all)"),
    index_dataset: Path = typer.Option(None, help="indexed dataset to project onto (one --domain only; "
                                                  "default: artifacts/<domain>/index)"),
    index_kind: str = typer.Option("chunked", help="chunked (stacks only, exact), exact, ivf or hnsw "
                                   "(an index built by `rlzero index`)"),
    workers: int = typer.Option(2, help="requests run at once, each in its own process with one torch thread "
                                "(about one per core)"),
    max_queue: int = typer.Option(32, help="requests that may wait for a worker; beyond that, 503"),
    time_limit: float = typer.Option(120.0, help="seconds a request may run before it is stopped (504)"),
) -> None:
    """Serve the web page: pick a domain, type a prompt or upload a video, see imagined / projected /
    behaviour videos side by side with the stage timings."""
    for d in domains:
        check_domain(d)
    import uvicorn

    from ..envs import DOMAINS
    from ..project import INDEX_KINDS
    from .app import WebConfig, create_app
    from .service import missing_artefacts

    for d in domains:
        if (why := missing_artefacts(d)) is not None:
            fail(why)
    served = tuple(dict.fromkeys(domains)) or tuple(d for d in DOMAINS if missing_artefacts(d) is None)
    if not served:
        fail("no domain has its artefacts yet; " + missing_artefacts("walker"))
    if max_upload_mb <= 0 or max_frames <= 0:
        fail("--max-upload-mb and --max-frames must be positive")
    if workers < 1 or max_queue < 0 or time_limit <= 0:
        fail("--workers must be at least 1, --max-queue at least 0 and --time-limit positive")
    if keep_outputs < 0:
        fail("--keep-outputs must be 0 (keep all) or positive")
    if index_kind not in INDEX_KINDS:
        fail(f"unknown --index-kind {index_kind!r}; choose one of: {', '.join(INDEX_KINDS)}")
    if index_dataset is not None and len(served) != 1:
        fail("--index-dataset serves one domain; name it with --domain")
    if host not in ("127.0.0.1", "localhost", "::1"):
        typer.secho(f"warning: --host {host} lets other machines use this page and upload to it",
                    fg=typer.colors.YELLOW, err=True)
    config = WebConfig(served, host, port, max_upload_mb, max_frames, outputs, seed, keep_outputs, index_dataset,
                       index_kind, workers, time_limit, max_queue)
    app = create_app(config)
    typer.echo(f"serving {', '.join(served)} on http://{host}:{port}/ with {workers} worker(s) "
               f"(outputs in {app.state.service.outputs})")
    uvicorn.run(app, host=host, port=port, log_level="warning")


def register(app: typer.Typer) -> None:
    """Add the ``serve`` command to the ``rlzero`` app."""
    app.command("serve")(serve)
