"""The placekit Python package on real data (../shared/data): the same models, descriptors,
answers and reports as the placekit command line, errors as PlacekitError, the GIL released
while it works."""

import json
import subprocess
import threading
import time

import numpy as np
import pytest

import placekit

CLASSES = ["bedroom", "bathroom", "kitchen", "living_room"]


def run(cli, *args):
    out = subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out.stdout


@pytest.fixture(scope="module")
def model(data):
    return placekit.train(data / "rooms6", classes=CLASSES, k=20, seed=3)


@pytest.fixture(scope="module")
def frames(data):
    files = []
    for c in CLASSES:
        files += sorted((data / "rooms6" / "test" / c).iterdir())[:8]
    return files


def test_a_model_trained_in_python_is_the_cli_models_bytes(data, cli, model, tmp_path):
    out = tmp_path / "cli.placekit"
    run(cli, "train", "--quiet", "--data", data / "rooms6", "--classes", ",".join(CLASSES), "--k", 20, "--seed", 3, "--out", out)
    assert model.to_bytes() == out.read_bytes()
    saved = tmp_path / "py.placekit"
    model.save(saved)
    assert saved.read_bytes() == out.read_bytes()
    again = placekit.load(saved)
    assert again.classes == CLASSES
    assert again.to_bytes() == out.read_bytes()
    assert 'k = 20' in model.config and 'seed = 3' in model.config
    # The summary is describe-model's text after its line on the file.
    described = run(cli, "describe-model", saved)
    assert described.split("\n", 1)[1] == model.summary()
    assert "naive Bayes" in model.summary()


def test_settings_with_dashes_and_other_descriptors_match_the_cli(data, cli, tmp_path):
    m = placekit.train(data / "rooms6", classes=CLASSES[:2], descriptor="gist", gist_orientations=[4, 4, 4, 4], codebook="som:5x5", integrate="window:10")
    out = tmp_path / "tbow.placekit"
    run(cli, "train", "--quiet", "--data", data / "rooms6", "--classes", ",".join(CLASSES[:2]), "--descriptor", "gist",
        "--gist-orientations", "4,4,4,4", "--codebook", "som:5x5", "--integrate", "window:10", "--out", out)
    assert m.to_bytes() == out.read_bytes()


def test_descriptors_of_numpy_images_are_the_cli_descriptors(data, cli, frames):
    f = frames[0]
    grey = placekit.read_image(f, grey=True)
    assert grey.dtype == np.uint8 and grey.ndim == 2
    ours = placekit.describe(grey)
    assert ours.shape == (16, 256) and ours.dtype == np.float32
    theirs = json.loads(run(cli, "describe", f, "--format", "json").splitlines()[0])
    flat = np.asarray(theirs["values"] if "values" in theirs else theirs["descriptor"], dtype=np.float32)
    np.testing.assert_array_equal(ours.ravel(), flat.ravel())
    # Colour images: the same grey conversion as a file's; colour descriptors see colours.
    rgb = placekit.read_image(f)
    assert rgb.shape == grey.shape + (3,)
    np.testing.assert_array_equal(placekit.describe(rgb), ours)
    gist = placekit.describe(rgb, descriptor="gist")
    gist_grey = placekit.describe(grey, descriptor="gist")
    # Colour GIST (the default) of the colours, against the same grey in all three channels.
    assert gist.ndim == 1 and gist.shape == gist_grey.shape
    assert not np.allclose(gist, gist_grey)
    np.testing.assert_array_equal(placekit.describe(np.stack([grey] * 3, axis=2), descriptor="gist"), gist_grey)
    cells, values = placekit.describe(rgb, descriptor="crfh")
    assert len(cells) == len(values) > 0 and np.all(np.diff(cells.astype(np.int64)) > 0)


def test_a_stream_answers_as_classify_with_both_integrators(data, cli, model, frames, tmp_path):
    path = tmp_path / "m.placekit"
    model.save(path)
    listing = tmp_path / "list.txt"
    listing.write_text("\n".join(str(f) for f in frames))
    images = [placekit.read_image(f) for f in frames]
    for flags, settings in [([], {}), (["--integrate", "window:5"], {"integrate": "window:5"}), (["--integrate", "bayes", "--p-stay", "0.9"], {"integrate": "bayes", "p_stay": 0.9})]:
        lines = run(cli, "classify", "--model", path, "--list", listing, "--format", "jsonl", *flags).splitlines()
        stream = model.stream(**settings)
        for image, line in zip(images, lines):
            want = json.loads(line)
            got = stream.push(image)
            assert got["predicted"] == want["predicted"] and got["filtered"] == want["filtered"], settings
            np.testing.assert_allclose(got["posterior"], want["posteriors"], rtol=1e-12)
            np.testing.assert_allclose(got["filtered_posterior"], want["filtered_posteriors"], rtol=1e-12)
    # reset forgets the evidence: the first answer again.
    s = model.stream(integrate="window:5")
    first = s.push(images[0])
    s.push(images[5])
    s.reset()
    np.testing.assert_array_equal(s.push(images[0])["filtered_posterior"], first["filtered_posterior"])
    # classify is one frame alone.
    one = model.classify(images[3])
    np.testing.assert_array_equal(one["filtered_posterior"], one["posterior"])


def test_evaluation_reports_are_the_cli_reports(data, cli, model, tmp_path):
    path = tmp_path / "m.placekit"
    model.save(path)
    report = model.evaluate(data / "rooms6", classes=CLASSES)
    js = tmp_path / "r.json"
    run(cli, "eval", "--quiet", "--model", path, "--data", data / "rooms6", "--classes", ",".join(CLASSES), "--json", js)
    assert report == json.loads(js.read_text())
    # A floor a broken pipeline would not reach (chance is 25 %).
    assert report["mean_class_accuracy"] > 0.35
    tour = tmp_path / "home1.csv"
    run(cli, "make-tour", "--labels", data / "sequences/vpc-labels/Home1/label.txt", "--images", data / "rooms6/test", "--out", tour, "--seed", 1)
    seq = model.evaluate_sequence(tour)
    js2 = tmp_path / "s.json"
    run(cli, "eval", "--quiet", "--model", path, "--sequence", tour, "--json", js2)
    cli_report = json.loads(js2.read_text())
    assert seq["unfiltered"] == cli_report["unfiltered"]
    assert seq["calibration"] == cli_report["calibration"]
    # Naive Bayes over 16 codewords is over-confident: its best temperature is above 1.
    assert seq["calibration"]["temperature"] > 1.5, seq["calibration"]
    assert seq["filtered"]["mean_class_accuracy"] == cli_report["mean_class_accuracy"]
    assert seq["filtered"]["mean_class_accuracy"] > seq["unfiltered"]["mean_class_accuracy"]


def test_errors_are_placekit_errors_with_the_librarys_message(data, model, tmp_path):
    with pytest.raises(placekit.PlacekitError, match="nonexistent.placekit"):
        placekit.load(tmp_path / "nonexistent.placekit")
    junk = tmp_path / "junk.placekit"
    junk.write_bytes(b"not a model")
    with pytest.raises(placekit.PlacekitError, match="not a placekit model"):
        placekit.load(junk)
    with pytest.raises(placekit.PlacekitError, match="codebok"):
        placekit.train(data / "rooms6", classes=CLASSES, codebok="kmeans")
    with pytest.raises(placekit.PlacekitError, match="invalid parameter `k`"):
        placekit.train(data / "rooms6", classes=CLASSES, k=0)
    with pytest.raises(placekit.PlacekitError, match=r"shape \(H, W\) or \(H, W, 3\)"):
        model.classify(np.zeros((4, 4, 2), np.uint8))
    with pytest.raises(TypeError):
        model.classify(np.zeros((64, 64), np.float32))
    with pytest.raises(placekit.PlacekitError, match="not contiguous"):
        model.classify(np.zeros((64, 128), np.uint8)[:, ::2])
    with pytest.raises(placekit.PlacekitError, match="window"):
        model.stream(integrate="window:0")
    # NaN and infinities meet the checks their flags meet (issue 29: one validation path; a
    # JSON hand-over could not carry them), and a value of no setting's type is named.
    with pytest.raises(placekit.PlacekitError, match="p-stay.*NaN"):
        placekit.train(data / "rooms6", classes=CLASSES, p_stay=float("nan"))
    with pytest.raises(placekit.PlacekitError, match="p-stay.*NaN"):
        model.stream(integrate="bayes", p_stay=float("nan"))
    with pytest.raises(placekit.PlacekitError, match="settings: k: a value of type dict"):
        placekit.train(data / "rooms6", classes=CLASSES, k={"a": 1})


def test_the_gil_is_released_while_training(data):
    ticks = 0
    stop = False

    def count():
        nonlocal ticks
        while not stop:
            ticks += 1
            time.sleep(0)

    t = threading.Thread(target=count)
    t.start()
    before = ticks
    placekit.train(data / "rooms6", classes=CLASSES[:2], k=10)
    during = ticks - before
    stop = True
    t.join()
    assert during > 1000, f"a Python thread ran {during} times while placekit trained"


def test_a_laser_model_streams_numpy_scans_as_classify_does(data, cli, tmp_path):
    log = data / "laser/carmen/freiburg-079-corrected.log.gz"
    labels = data / "laser/carmen/freiburg-079-place-labels.csv"
    path = tmp_path / "b79.placekit"
    run(cli, "train", "--quiet", "--laser-log", log, "--labels", labels, "--scan-stride", 10, "--out", path)
    model = placekit.load(path)
    lines = run(cli, "classify", "--model", path, "--laser-log", log, "--format", "jsonl").splitlines()[:300]
    # The scans as numpy, read here from the log's FLASER lines (360 beams, 0.5 degree apart
    # from -90 degrees; the log's maximum range 80.99 m), in log order as classify reads them.
    import gzip
    import math
    scans = []
    with gzip.open(log, "rt") as f:
        for line in f:
            if line.startswith("FLASER"):
                fields = line.split()
                n = int(fields[1])
                scans.append(np.array([float(x) for x in fields[2:2 + n]], np.float32))
                if len(scans) == len(lines):
                    break
    stream = model.stream()
    for ranges, line in zip(scans, lines):
        want = json.loads(line)
        got = stream.push_scan(ranges, -math.pi / 2, math.pi / 360, 80.99)
        assert got["filtered"] == want["filtered"]
        np.testing.assert_allclose(got["filtered_posterior"], want["filtered_posteriors"], rtol=1e-9)
    with pytest.raises(placekit.PlacekitError, match="NaN"):
        stream.push_scan(np.full(360, np.nan, np.float32), -math.pi / 2, math.pi / 360, 80.99)
    with pytest.raises(placekit.PlacekitError, match="trained on"):
        stream.push_scan(np.ones(100, np.float32), -math.pi / 2, math.pi / 360, 80.99)


def test_a_laser_model_trained_in_python_is_the_cli_models_bytes(data, cli, tmp_path):
    log = data / "laser/carmen/freiburg-079-corrected.log.gz"
    labels = data / "laser/carmen/freiburg-079-place-labels.csv"
    out = tmp_path / "cli.placekit"
    run(cli, "train", "--quiet", "--laser-log", log, "--labels", labels, "--split", "x:median", "--part", "above",
        "--scan-stride", 20, "--rounds", 30, "--out", out)
    model = placekit.train_scans(log, labels=[labels], split="x:median", part="above", scan_stride=20, rounds=30)
    assert model.to_bytes() == out.read_bytes()
    assert "rounds = 30" in model.config
    # Tested on the other side of the line: the single-shot protocol's report.
    js = tmp_path / "single-shot.json"
    run(cli, "eval", "--quiet", "--protocol", "single-shot", "--laser-log", log, "--labels", labels, "--split", "x:median",
        "--part", "above", "--scan-stride", 20, "--rounds", 30, "--json", js)
    report = model.evaluate_scans(log, labels=labels, split="x:median", part="below")
    both = {**report["filtered"], "unfiltered": report["unfiltered"], "calibration": report["calibration"]}
    assert both == json.loads(js.read_text())
    # Three places (corridor, doorway, room): chance is 33 % (this model scores about 50 %).
    assert report["unfiltered"]["mean_class_accuracy"] > 0.45, report["unfiltered"]["mean_class_accuracy"]
    with pytest.raises(placekit.PlacekitError, match="the axis is x or y"):
        placekit.train_scans(log, labels=labels, split="z:3")
    with pytest.raises(placekit.PlacekitError, match="below or above"):
        placekit.train_scans(log, labels=labels, split="x:median", part="left")
    with pytest.raises(placekit.PlacekitError, match="2 label files for 1 CARMEN logs"):
        placekit.train_scans(log, labels=[labels, labels])


def read_without_placekit(path):
    """A model file read by safetensors, numpy and json alone (docs/model-format.md): the
    document with every tensor reference replaced by its array."""
    from safetensors import safe_open
    from safetensors.numpy import load_file

    with safe_open(str(path), framework="np") as f:
        doc = json.loads(f.metadata()["placekit"])
    tensors = load_file(str(path))

    def resolve(v):
        if isinstance(v, dict):
            if "$tensor" in v:
                return tensors[v["$tensor"]]
            return {k: resolve(x) for k, x in v.items()}
        if isinstance(v, list):
            return [resolve(x) for x in v]
        return v

    return doc, resolve(doc["model"])


def test_a_model_file_is_read_by_safetensors_and_numpy_alone(model, frames, tmp_path):
    path = tmp_path / "m.placekit"
    model.save(path)
    doc, m = read_without_placekit(path)
    assert doc["format"] == "placekit-model" and doc["version"] == 9
    assert m["classes"]["names"] == CLASSES
    codebooks = m["quantizer"]["PerWindowKMeans"]
    nb = m["classifier"]["NaiveBayes"]
    assert len(codebooks) == 16 and codebooks[0]["centroids"].dtype == np.float32
    table = nb["log_prob"].reshape(len(CLASSES), nb["table_len"])
    # VPC's frame posterior in numpy: the nearest codeword per sub-window, naive Bayes.
    for f in frames[::4]:
        d = placekit.describe(placekit.read_image(f))
        words = []
        for w, cb in enumerate(codebooks):
            centroids = cb["centroids"].reshape(-1, cb["dim"])
            words.append(int(np.argmin(((centroids - d[w]) ** 2).sum(axis=1))))
        log = np.asarray(nb["log_prior"]) + table[:, np.asarray(nb["offsets"]) + np.asarray(words)].sum(axis=1)
        posterior = np.exp(log - log.max())
        posterior /= posterior.sum()
        np.testing.assert_allclose(posterior, model.classify(placekit.read_image(f))["posterior"], rtol=1e-9)


def test_the_protocols_give_the_cli_reports(data, cli, tmp_path):
    classes = ["bedroom", "kitchen", "bathroom"]
    out = tmp_path / "splits.json"
    run(cli, "eval", "--quiet", "--protocol", "random-splits", "--data", data / "rooms6", "--classes", ",".join(classes),
        "--splits", 2, "--train-per-class", 15, "--k", 10, "--seed", 4, "--json", out)
    r = placekit.random_splits(data / "rooms6", splits=2, train_per_class=15, classes=classes, k=10, seed=4)
    assert r == json.loads(out.read_text())
    assert r["seeds"] == [4, 5] and len(r["splits"]) == 2 and r["mean_class_accuracy"]["mean"] > 100 / 3
    # Three "homes" of ten images per class each, drawn from rooms6's training images.
    homes = tmp_path / "homes"
    for c in classes:
        files = sorted((data / "rooms6" / "train" / c).iterdir())[:30]
        for i, f in enumerate(files):
            d = homes / f"home{i % 3 + 1}" / c
            d.mkdir(parents=True, exist_ok=True)
            (d / f.name).symlink_to(f)
    out = tmp_path / "logo.json"
    run(cli, "eval", "--quiet", "--protocol", "leave-one-group-out", "--data", homes, "--k", 8, "--json", out)
    r = placekit.leave_one_group_out(homes, k=8)
    assert r == json.loads(out.read_text())
    assert sorted(r["groups"]) == ["home1", "home2", "home3"]
    with pytest.raises(placekit.PlacekitError, match="at least one split"):
        placekit.random_splits(data / "rooms6", splits=0)
    # Two "tours" of different rooms6 photographs of the same rooms, train on one, test on the other.
    tours = []
    for t in range(2):
        rows = ["path,label"]
        for c in classes:
            rows += [f"{f},{c}" for f in sorted((data / "rooms6" / "train" / c).iterdir())[t * 20:(t + 1) * 20]]
        tours.append(tmp_path / f"tour{t}.csv")
        tours[-1].write_text("\n".join(rows) + "\n")
    out = tmp_path / "pairs.json"
    run(cli, "eval", "--quiet", "--protocol", "sequence-pairs", "--sequence", tours[0], "--sequence", tours[1], "--k", 8, "--json", out)
    r = placekit.sequence_pairs(tours, k=8)
    assert r == json.loads(out.read_text())
    assert [(p["train"], p["test"]) for p in r["pairs"]] == [(str(tours[0]), str(tours[1])), (str(tours[1]), str(tours[0]))]


def test_the_window_sweep_gives_the_cli_report(data, cli, model, frames, tmp_path):
    path = tmp_path / "m.placekit"
    model.save(path)
    # A tour through the rooms: runs of each class's test photographs, in two segments.
    rows = ["path,label,segment"]
    for i, f in enumerate(frames + frames[::-1]):
        rows.append(f"{f},{f.parent.name},{i // len(frames)}")
    seq = tmp_path / "tour.csv"
    seq.write_text("\n".join(rows) + "\n")
    out = tmp_path / "sweep.json"
    run(cli, "eval", "--quiet", "--model", path, "--sequence", seq, "--sweep-window", "1,5,inf", "--json", out)
    r = model.sweep_window([seq], [1, 5, "inf"])
    want = json.loads(out.read_text())
    assert want.pop("sequences") == [str(seq)]
    assert r == want
    assert [s["integrator"] for s in r["sweep"]] == ["window, reset none", "window, reset oracle", "window, reset auto"]
    assert r["sweep"][0]["window"] == ["1", "5", "inf"]
    # L = 1 is single frames.
    assert r["sweep"][0]["mean_class_accuracy"][0] == r["single_frames"]
    with pytest.raises(placekit.PlacekitError, match="window length"):
        model.sweep_window([seq], [0])


def test_the_exploratory_protocol_reports_as_the_cli(cli, tmp_path):
    # Twelve generated apartments toured room by room (one DR file per room; no real data).
    dr = tmp_path / "dr"
    run(cli, "simulate", "--generated", 12, "--scans", 120, "--out", dr, "-q")
    runs = [
        ("summary", {"classifier": "svm:linear", "c_grid": [0.1, 10]}, ["--classifier", "svm:linear", "--c-grid", "0.1,10"]),
        ("vote", {"rounds": 20}, ["--rounds", 20]),
    ]
    for decision, flags, cli_flags in runs:
        js = tmp_path / f"{decision}.json"
        run(cli, "eval", "--protocol", "exploratory", "--laser-log", dr, "--trials", 4, "--scan-stride", 4,
            "--room-decision", decision, "--seed", 5, "--json", js, "-q", *cli_flags)
        report = placekit.exploratory(dr, trials=4, scan_stride=4, room_decision=decision, seed=5, **flags)
        assert report == json.loads(js.read_text())
        assert report["classes"] == ["living_room", "corridor", "bathroom", "bedroom"]
        assert len(report["trials"]) == 4
        # Four categories: chance is 25 %.
        assert report["mean_success_rate"][0] > 0.6, report["mean_success_rate"]
    with pytest.raises(placekit.PlacekitError, match="trials"):
        placekit.exploratory(dr, trials=0)
    with pytest.raises(placekit.PlacekitError, match="summary or vote"):
        placekit.exploratory(dr, room_decision="median")
    with pytest.raises(placekit.PlacekitError, match="Domestic Rooms"):
        placekit.exploratory(room_of_another_category(tmp_path))


def room_of_another_category(tmp_path):
    """A DR folder whose one room is of a category that is not a Domestic Rooms one."""
    src = next((tmp_path / "dr" / "bathroom").iterdir())
    other = tmp_path / "other" / "garage"
    other.mkdir(parents=True)
    (other / src.name).write_text(src.read_text())
    return other.parent


def test_a_fused_stream_answers_as_classify_does_over_a_bag_of_both_senses(data, cli, tmp_path):
    # A generated apartment toured across rooms, seen by a camera (rooms6 photographs) too.
    run(cli, "simulate", "--generated", 6, "--scans", 100, "--out", tmp_path / "rooms", "-q")
    run(cli, "train", "-q", "--laser-log", tmp_path / "rooms", "--out", tmp_path / "laser.placekit")
    run(cli, "simulate", "--generated", 1, "--skip", 50, "--tour", "cross-room", "--visits", 5,
        "--out", tmp_path / "tours", "-q")
    run(cli, "train", "-q", "--data", data / "rooms6/test", "--classes",
        "bathroom,bedroom,entrance_hall,living_room", "--out", tmp_path / "camera.placekit")
    scans, track = tmp_path / "tours/apartment-50.txt", tmp_path / "camera.csv"
    run(cli, "make-tour", "--laser-tour", scans, "--images", data / "rooms6/train", "--map",
        "corridor=entrance_hall", "--uninformative", 0.2, "--out", track)
    fusion = tmp_path / "fusion.toml"
    run(cli, "eval", "-q", "--model", tmp_path / "camera.placekit", "--model", tmp_path / "laser.placekit",
        "--class-map", "entrance_hall=corridor", "--sequence", track, "--laser-log", scans,
        "--learn-transitions", "--save-fusion", fusion)
    bag = tmp_path / "tour.mcap"
    run(cli, "make-bag", "--laser-log", scans, "--sequence", track, "--out", bag)
    lines = run(cli, "classify", "--fusion", fusion, "--bag", bag, "--topic", "/camera/image_raw/compressed",
                "--topic", "/scan", "--format", "jsonl").splitlines()
    # The same frames pushed from numpy in the bag's order: by time, an image before a scan.
    events = []
    for row in track.read_text().splitlines()[1:]:
        path, _label, _segment, time = row.split(",")
        events.append((float(time), 0, track.parent / path))
    for row in scans.read_text().splitlines():
        if row.startswith("#"):
            continue
        f = row.split()
        n = int(f[8])
        ranges = np.array([np.float32(float(x)) for x in f[9:9 + n]], np.float32)
        events.append((float(f[0]), 1, (ranges, np.float32(float(f[5])), np.float32(float(f[6])), np.float32(float(f[7])))))
    events.sort(key=lambda e: (e[0], e[1]))
    stream = placekit.FusedStream(fusion=str(fusion))
    assert stream.classes == ["bathroom", "bedroom", "corridor", "living_room"]
    assert len(events) == len(lines)
    for (time, model, frame), line in zip(events, lines):
        want = json.loads(line)
        if model == 0:
            got = stream.push(0, placekit.read_image(str(frame)), time)
        else:
            got = stream.push_scan(1, frame[0], frame[1], frame[2], frame[3], time)
        assert got["filtered"] == want["filtered"]
        np.testing.assert_allclose(got["filtered_posterior"], want["filtered_posteriors"], rtol=1e-9, atol=1e-300)
    with pytest.raises(placekit.PlacekitError, match="no model 2"):
        stream.push_scan(2, frame[0], frame[1], frame[2], frame[3], time)
    # Without the class map the camera's entrance hall is not the laser's corridor.
    two = [str(tmp_path / "camera.placekit"), str(tmp_path / "laser.placekit")]
    assert placekit.FusedStream(models=two).classes == ["bathroom", "bedroom", "living_room"]
    with pytest.raises(placekit.PlacekitError, match="names the models"):
        placekit.FusedStream(fusion=str(fusion), models=two)


def test_a_log_labels_its_map_as_the_cli_does_and_a_pose_finds_its_room(data, cli, tmp_path):
    log = data / "laser/carmen/freiburg-079-corrected.log.gz"
    labels = data / "laser/carmen/freiburg-079-place-labels.csv"
    model = placekit.train_scans(log, labels=labels, split="x:median", part="below")
    labelled = placekit.label_map(model, log, labels=labels, split="x:median", part="above")
    path = tmp_path / "left.placekit"
    model.save(path)
    want = json.loads(run(cli, "map", "--quiet", "--model", path, "--laser-log", log, "--labels", labels,
                          "--split", "x:median", "--part", "above", "--json"))
    got = labelled.to_dict()
    assert got["rooms"] == want["rooms"] and got["doorways"] == want["doorways"]
    assert got["score"]["area_share"] >= 0.95, got["score"]
    # A room its scans saw: the lookup at its centre names it and its category.
    room = next(r for r in got["rooms"] if "category" in r and r["area_m2"] > 10)
    at = labelled.lookup(*room["centre"])
    assert at == {"room": room["id"], "category": room["category"], "confidence": room["confidence"]}
    assert labelled.lookup(1e6, 1e6) is None
    labelled.save_geojson(tmp_path / "rooms.geojson")
    features = json.loads((tmp_path / "rooms.geojson").read_text())["features"]
    assert len(features) == len(got["rooms"])
    with pytest.raises(placekit.PlacekitError, match="room-decision"):
        placekit.label_map(model, log, room_decision="median")
    with pytest.raises(placekit.PlacekitError, match="simulated scans"):
        placekit.label_map(model)
