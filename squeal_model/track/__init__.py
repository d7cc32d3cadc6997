"""The track under the wheel (issue 29, in part): the rail's receptance at the contact.

    parameters.py   the track's data (rail, pad, sleeper, ballast) as frozen dataclasses, the JSON
                    track file and its checks
    presets.py      published parameter sets (UIC60 / UIC54 on monobloc sleepers with soft, medium
                    and stiff pads; a slab track), each with its source
    receptance.py   the rail as a Timoshenko beam on discrete two-layer supports: point and transfer
                    receptances, the pinned-pinned frequencies, the decay rates (EN 15461)
    cli.py          the ``track`` command

May import: squeal_model.parameters and each other. Not yet coupled to the wheel (the contact sees
a rigid rail in every analysis and FMU).
"""
