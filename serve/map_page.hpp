#pragma once
// The map page that `routepref serve` answers at `/`: Leaflet (Debian's libjs-leaflet, served
// by the server itself at /leaflet/; no tile server, the network is the map), the served
// model's network coloured by learned cost, routes between two clicked points (the model's
// most likely and its alternatives with probabilities, the fastest), and the destination
// posterior after a clicked trip so far. `?route=LON,LAT;LON,LAT` and `?trip=LON,LAT;...`
// ask on load what the clicks would ask (the browser test's way in).
namespace routepref::serve {

inline constexpr const char* kMapPage = R"HTML(<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>routepref map</title>
<link rel="stylesheet" href="/leaflet/leaflet.css">
<script src="/leaflet/leaflet.js"></script>
<style>
html, body, #map { height: 100%; margin: 0; background: #ffffff; }
#panel { position: absolute; top: 10px; right: 10px; z-index: 1000; background: #ffffff;
         padding: 8px 10px; font: 13px sans-serif; max-width: 320px;
         box-shadow: 0 1px 4px rgba(0,0,0,.4); }
#panel ol { margin: 4px 0 0 0; padding-left: 18px; }
.swatch { display: inline-block; width: 14px; height: 4px; vertical-align: middle; }
</style>
</head>
<body>
<div id="map"></div>
<div id="panel">
  <label>model <select id="model"></select></label>
  <div>
    <label><input type="radio" name="mode" value="route" checked> route (click two points)</label><br>
    <label><input type="radio" name="mode" value="trip"> trip so far (click its points)</label>
    <button id="where">where to?</button>
  </div>
  <button id="clear">clear</button>
  <div id="status">loading the network ...</div>
  <ol id="answers"></ol>
</div>
<script>
"use strict";
// The learned route's colour is the only magenta on the page: the browser test counts it.
const LEARNED = "#cc00cc", ALTERNATIVE = "#e68ae6", FASTEST = "#1f77b4";
const map = L.map("map", {preferCanvas: true, zoomSnap: 0});
const status = (text) => { document.getElementById("status").textContent = text; };
const answers = document.getElementById("answers");
let network = null, overlay = L.layerGroup().addTo(map), clicks = [];

const get = (url) => fetch(url).then((r) => r.json().then((body) => {
  if (!r.ok) throw new Error(body.message || r.statusText);
  return body;
}));
const model = () => document.getElementById("model").value;
const mode = () => document.querySelector("input[name=mode]:checked").value;
const lonlat = (p) => p.lng.toFixed(6) + "," + p.lat.toFixed(6);

function clear() {
  overlay.clearLayers();
  answers.innerHTML = "";
  clicks = [];
}

function item(colour, text) {
  const li = document.createElement("li");
  li.innerHTML = '<span class="swatch" style="background:' + colour + '"></span> ';
  li.appendChild(document.createTextNode(text));
  li.className = "answer";
  answers.appendChild(li);
}

function drawRoute(feature, colour, weight, dashed) {
  L.geoJSON(feature, {style: {color: colour, weight: weight, opacity: 1,
                              dashArray: dashed ? "8 6" : null}}).addTo(overlay);
}

async function route(points) {
  clear();
  points.forEach((p) => L.circleMarker(p, {radius: 5, color: "#333333"}).addTo(overlay));
  const path = lonlat(points[0]) + ";" + lonlat(points[1]);
  status("asking for routes ...");
  try {
    const [learned, fastest] = await Promise.all([
      get("/route/v1/" + encodeURIComponent(model()) + "/" + path + "?alternatives=3"),
      get("/route/v1/fastest/" + path)]);
    drawRoute(fastest.geojson.features[0], FASTEST, 4, true);
    learned.geojson.features.slice(1).forEach((f) => drawRoute(f, ALTERNATIVE, 4, false));
    drawRoute(learned.geojson.features[0], LEARNED, 6, false);
    learned.routes.forEach((r, i) => item(i === 0 ? LEARNED : ALTERNATIVE,
        (i === 0 ? "most likely" : "alternative") + ": p = " + r.probability.toPrecision(2) +
        ", " + (r.length_m / 1000).toFixed(2) + " km"));
    const f = fastest.routes[0];
    item(FASTEST, "fastest: " + (f.length_m / 1000).toFixed(2) + " km, " +
         Math.round(f.travel_time_s) + " s");
    status(learned.routes.length + " routes");
  } catch (e) {
    status("no route: " + e.message);
  }
}

async function destination(points) {
  overlay.clearLayers();
  answers.innerHTML = "";
  L.polyline(points, {color: "#000000", weight: 4}).addTo(overlay);
  status("asking where the trip goes ...");
  try {
    const d = await get("/destination/v1/" + encodeURIComponent(model()) + "/" +
                        points.map(lonlat).join(";") + "?k=10");
    const top = d.areas.length ? d.areas[0].probability : 1;
    d.areas.forEach((a) => L.circleMarker([a.lat, a.lon], {
      radius: 6 + 18 * Math.sqrt(a.probability / top), color: "#bd0026", weight: 1,
      fillColor: "#f03b20", fillOpacity: 0.2 + 0.6 * a.probability / top}).addTo(overlay));
    d.areas.forEach((a, i) => item("#f03b20", "area " + (i + 1) + ": p = " +
                                   a.probability.toPrecision(2)));
    status(d.areas.length + " destination areas");
  } catch (e) {
    status("no prediction: " + e.message);
  }
}

map.on("click", (e) => {
  clicks.push(e.latlng);
  L.circleMarker(e.latlng, {radius: 4, color: "#000000"}).addTo(overlay);
  if (mode() === "route" && clicks.length === 2) route(clicks);
});
document.getElementById("clear").onclick = clear;
document.getElementById("where").onclick = () => { if (clicks.length) destination(clicks); };

async function loadNetwork() {
  clear();
  if (network) map.removeLayer(network);
  const geo = await get("/network/v1/" + encodeURIComponent(model()));
  network = L.geoJSON(geo, {style: (f) => ({color: f.properties.colour, weight: 2, opacity: 1}),
                            interactive: false}).addTo(map);
  map.fitBounds(network.getBounds());
  status("click two points for routes");
}

async function start() {
  const models = (await get("/models")).models;
  const select = document.getElementById("model");
  models.forEach((m) => select.add(new Option(m.name, m.name)));
  select.onchange = loadNetwork;
  await loadNetwork();
  const q = new URLSearchParams(location.search);
  const parse = (s) => s.split(";").map((p) => { const [lon, lat] = p.split(",").map(Number);
                                                  return L.latLng(lat, lon); });
  if (q.get("route")) await route(parse(q.get("route")));
  else if (q.get("trip")) await destination(parse(q.get("trip")));
}
start().catch((e) => status("error: " + e.message));
</script>
</body>
</html>
)HTML";

}  // namespace routepref::serve
