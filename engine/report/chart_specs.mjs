// The report's charts, authored in Vega-Lite. compile_charts.mjs compiles them to Vega
// at build time (the page then needs neither the Vega-Lite library nor its compile,
// which were a third of the time to open a report); the page fills in what depends on
// the report (report_page.cpp's page script):
//   - "@name@" placeholders: a string that is exactly a placeholder becomes the value
//     (a number, an array, a string); a placeholder inside an expression (tooltip
//     titles) becomes the text of a string literal;
//   - the named datasets (`data: {name}`) get their rows as `values`.
// Bins, samples and boundaries come from C++; these only say how they are drawn.

// Histogram of the metric (Figures 7-9): every setup behind (light blue), per bin the
// included (green, left half) and excluded (red, right half) setups, and the limit and
// switch-over thresholds as labelled vertical lines.
// Datasets: bars {series, x0, x1, from, to, count}; lines {value, label, colour, ypix}.
const colours = {'all setups': '#a6cee3', included: '#2ca02c', excluded: '#d62728'};
export const histogram = {
  $schema: 'https://vega.github.io/schema/vega-lite/v5.json',
  width: '@width@',
  height: 280,
  params: [{name: 'x_domain', value: '@x_domain@'}, {name: 'y_domain', value: '@y_domain@'}],
  title: {text: '@title@', subtitle: '@subtitle@'},
  layer: [
    {data: {name: 'bars'}, mark: {type: 'bar'},
     encoding: {
       x: {field: 'x0', type: 'quantitative', title: '@metric@', scale: {domain: {expr: 'x_domain'}, nice: false, zero: false}},
       x2: {field: 'x1'},
       y: {field: 'count', type: 'quantitative', title: 'setups', stack: null, scale: {domain: {expr: 'y_domain'}, nice: true}},
       y2: {datum: 0},
       color: {field: 'series', type: 'nominal', title: null,
               scale: {domain: Object.keys(colours), range: Object.values(colours)}, legend: {orient: 'top-right'}},
       tooltip: [{field: 'series'}, {field: 'from', format: '.4g'}, {field: 'to', format: '.4g'}, {field: 'count'}]}},
    {data: {name: 'lines'}, mark: {type: 'rule', strokeWidth: 2},
     encoding: {x: {field: 'value', type: 'quantitative'}, color: {field: 'colour', type: 'nominal', scale: null},
                tooltip: [{field: 'label'}]}},
    // The labels twice: a white halo, then the text, so they read over the bars.
    ...[true, false].map((halo) => ({
      data: {name: 'lines'},
      mark: Object.assign({type: 'text', align: 'left', dx: 4, fontWeight: 'bold'},
                          halo ? {stroke: '#ffffff', strokeWidth: 4, strokeOpacity: 0.9} : {}),
      encoding: {x: {field: 'value', type: 'quantitative'}, y: {field: 'ypix', type: 'quantitative', scale: null},
                 text: {field: 'label'}, color: {field: 'colour', type: 'nominal', scale: null}}})),
  ],
};

// Scatterplot of a rule set's sample in one plane (Figures 5-6): points coloured by the
// metric, included circles and excluded crosses (the legend selects one), the
// requirements' boundaries in red with their labels; drag to pan, wheel to zoom.
//
// The points are not Vega marks: 20 000 symbol items cost Vega most of a second to
// encode, bound and draw when a report opens (docs/report.md, "Size and speed"). They
// are one image item over the plot area (layer "cloud") whose picture is a canvas the
// page script paints from the sample (report_page.cpp, mountscreenCloud): an
// expression function of the x, y and colour scales' domains and ranges and of the
// legend selection, so Vega calls it again whenever a zoom, a pan or a legend click
// changes one of them. compile_charts.mjs moves the mark's `url` to the channel
// `image` (Vega draws an image item's `image`, a canvas, when it has no url; its SVG
// export writes that canvas as a PNG data URL). The point layer stays, with no rows:
// it makes the colour bar and the circle/cross legend, carries the zoom and the legend
// selection, and says how a point looks; `usermeta.cloud` gives the page the same
// sizes and opacities, so both are written once, here.
// Datasets: cloud {cloud: element id} (one row); points (no rows); boundaries {x, y,
// key, requirement}; labels {x, y, text} (placed by the page script, in data units).
const point = {included: {shape: 'circle', size: 12}, excluded: {shape: 'cross', size: 22}, opacity: 0.8, faded: 0.04};
export const scatter = {
  $schema: 'https://vega.github.io/schema/vega-lite/v5.json',
  width: 520,
  height: 400,
  params: [{name: 'x_domain', value: '@x_domain@'}, {name: 'y_domain', value: '@y_domain@'},
           {name: 'v_domain', value: '@v_domain@'}],
  title: {text: '@title@', subtitle: '@subtitle@'},
  usermeta: {cloud: point},
  layer: [
    // domain('color') is an argument so that the colour scale is up to date when the
    // function reads it; data('pick_store') is the legend selection.
    {name: 'cloud', data: {name: 'cloud'},
     mark: {type: 'image', aspect: false, tooltip: {expr: 'datum'},
            url: {expr: "mountscreenCloud(datum.cloud, domain('x'), domain('y'), range('x'), range('y'), domain('color'), data('pick_store'))"}},
     encoding: {x: {value: 0}, x2: {value: 'width'}, y: {value: 0}, y2: {value: 'height'}}},
    {data: {name: 'points'},
     params: [{name: 'zoom', select: 'interval', bind: 'scales'},
              {name: 'pick', select: {type: 'point', fields: ['setup']}, bind: 'legend'}],
     mark: {type: 'point', filled: true, opacity: point.opacity},
     encoding: {
       x: {field: 'x', type: 'quantitative', title: '@x@', scale: {domain: {expr: 'x_domain'}, nice: false, zero: false}},
       y: {field: 'y', type: 'quantitative', title: '@y@', scale: {domain: {expr: 'y_domain'}, nice: false, zero: false}},
       color: {field: 'v', type: 'quantitative', title: '@metric@',
               scale: {scheme: 'viridis', domain: {expr: 'v_domain'}, clamp: true}, legend: {gradientLength: 260}},
       shape: {field: 'setup', type: 'nominal', title: null,
               scale: {domain: ['included', 'excluded'], range: [point.included.shape, point.excluded.shape]}},
       size: {condition: {test: "datum.setup === 'excluded'", value: point.excluded.size}, value: point.included.size},
       opacity: {condition: {param: 'pick', value: point.opacity}, value: point.faded}}},
    {data: {name: 'boundaries'}, mark: {type: 'line', color: '#e4002b', strokeWidth: 2.5, clip: true},
     encoding: {x: {field: 'x', type: 'quantitative'}, y: {field: 'y', type: 'quantitative'},
                detail: {field: 'key'}, order: {field: 'x'}, tooltip: [{field: 'requirement'}]}},
    // The label twice: a white halo, then the text, so it reads over the points.
    ...[true, false].map((halo) => ({
      data: {name: 'labels'},
      mark: Object.assign({type: 'text', color: '#e4002b', fontWeight: 'bold', baseline: 'middle', clip: true},
                          halo ? {stroke: '#ffffff', strokeWidth: 4, strokeOpacity: 0.9} : {}),
      encoding: {x: {field: 'x', type: 'quantitative'}, y: {field: 'y', type: 'quantitative'}, text: {field: 'text'}}})),
  ],
  // No aria descriptions: the canvas renderer does not use them.
  config: {aria: false},
};

// The discovery ranking (`screen suggest --report`): one horizontal bar per candidate,
// its RPI at the search's objective, coloured by its kind (the reference rule set, the
// line candidates, the best single limits of the ranking), best at the top.
// Datasets: bars {label, kind, rpi, order}.
const kinds = {reference: '#7f7f7f', line: '#1f77b4', 'single limit': '#ff7f0e'};
export const ranking = {
  $schema: 'https://vega.github.io/schema/vega-lite/v5.json',
  width: 560,
  height: {step: 16},
  title: {text: '@title@', subtitle: '@subtitle@'},
  data: {name: 'bars'},
  mark: {type: 'bar'},
  encoding: {
    y: {field: 'label', type: 'nominal', title: null, sort: {field: 'order'}, axis: {labelLimit: 420}},
    x: {field: 'rpi', type: 'quantitative', title: '@axis@', scale: {zero: true}},
    color: {field: 'kind', type: 'nominal', title: null,
            scale: {domain: Object.keys(kinds), range: Object.values(kinds)}, legend: {orient: 'top'}},
    tooltip: [{field: 'label'}, {field: 'kind'}, {field: 'rpi', format: '.4f'}],
  },
  config: {aria: false},
};
