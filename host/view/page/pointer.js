// Pointer events (mouse, pen and touch alike) of a widget's canvas, routed to its
// onDown / onMove / onUp methods; a cancelled pointer ends the drag like a release.
'use strict';

DtvrView.listenToPointer = function (element, widget) {
  element.addEventListener('pointerdown', (e) => widget.onDown(e));
  element.addEventListener('pointermove', (e) => widget.onMove(e));
  element.addEventListener('pointerup', (e) => widget.onUp(e));
  element.addEventListener('pointercancel', (e) => widget.onUp(e));
};
