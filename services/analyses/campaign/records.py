"""A campaign's stored records (``campaign_chunks.records``) read back, and its samples' CSV:
no model code, so the gateway serves the CSV without loading the kernels.

A record (:func:`services.analyses.campaign.run.sample_record`) is
``{"k", "inputs", "casualty_expectation", "casualty_area_m2", "fragments": [[id, name,
demised, demise altitude (km), impact energy (J), casualty area (m^2)], ...]}``.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable, Iterator

from sqlalchemy import select
from sqlalchemy.orm import Session

from services.platform.orm import CampaignChunk

_chunks = CampaignChunk.__table__


def json_key(ident) -> str:
    """A fragment id as a JSON object key (ids are names or numbers)."""
    return ident if isinstance(ident, str) else f"#{ident}"


class StoredRecords:
    """A campaign's stored records in sample order, read chunk by chunk each time it is
    iterated (a server-side cursor on PostgreSQL): the finishing step and the CSV never hold
    more than a few chunks of them."""

    def __init__(self, session: Session, job_id: str):
        self.session, self.job_id = session, job_id

    def __iter__(self) -> Iterator[dict]:
        rows = self.session.execute(
            select(_chunks.c.records)
            .where(_chunks.c.job_id == self.job_id, _chunks.c.done.is_(True))
            .order_by(_chunks.c.first_sample).execution_options(yield_per=16))
        for (records,) in rows:
            yield from records


#: the CSV goes out in pieces of about this many bytes
CSV_PIECE_BYTES = 1 << 16


def samples_csv(input_paths: list[str], records: Iterable[dict], fragments: list[dict]
                ) -> Iterator[str]:
    """Every sample, a line at a time after the header: its inputs (``input_paths``, the
    result's order), E_c, the casualty area and per fragment (the result's, in its order)
    demised, demise altitude, impact energy and casualty area. Streamed: the gateway serves
    it from the stored records without holding them."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    keys = [json_key(f["id"]) for f in fragments]
    header = ["sample", *input_paths, "casualty_expectation", "casualty_area_m2"]
    for f in fragments:
        header += [f"{f['id']}:{col}" for col in ("demised", "demise_altitude_km",
                                                  "impact_energy_j", "casualty_area_m2")]
    writer.writerow(header)
    for r in records:
        cells: dict[str, list] = {json_key(f[0]): [int(f[2]), f[3], f[4], f[5]]
                                  for f in r["fragments"]}
        row = [r["k"], *(repr(v) for v in r["inputs"]), repr(r["casualty_expectation"]),
               repr(r["casualty_area_m2"])]
        for key in keys:
            row += ["" if v is None else (v if isinstance(v, int) else repr(v))
                    for v in cells.get(key, ["", None, None, None])]
        writer.writerow(row)
        if out.tell() > CSV_PIECE_BYTES:
            yield out.getvalue()
            out.seek(0)
            out.truncate()
    yield out.getvalue()


